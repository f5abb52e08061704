#include "preview_stream.hpp"

#include <cstring>
#include <filesystem>

namespace landmesh {

std::filesystem::path previewBandPath(const std::filesystem::path& outDir, int64_t tileRow) {
  return outDir / ".landmesh" / "preview" / (std::to_string(tileRow) + ".band");
}

PreviewStream::PreviewStream(const RunContext& ctx)
    : ctx_(ctx), done_(static_cast<std::size_t>(ctx.plan.Nh), 0), file_(ctx.outDir / "preview.png", ctx.tmpDir) {
  if (ctx.preview.width < 1 || ctx.preview.height < 1) {
    status_ = Status::runtime("PNG encoding failed: an image of " + std::to_string(ctx.preview.width) + " x " +
                              std::to_string(ctx.preview.height));
    return;
  }
  status_ = file_.append(pngHead(ctx.preview.width, ctx.preview.height));
}

void PreviewStream::tileDone(TileKey k) {
  if (k.row < 0 || k.row >= ctx_.plan.Nh) return;
  ++done_[static_cast<std::size_t>(k.row)];
  while (nextTileRow_ < ctx_.plan.Nh && done_[static_cast<std::size_t>(nextTileRow_)] == ctx_.plan.Nw)
    emitTileRow(nextTileRow_++);
}

Status PreviewStream::finish() {
  while (nextTileRow_ < ctx_.plan.Nh) emitTileRow(nextTileRow_++);
  emitBlackUpTo(ctx_.preview.height);
  if (status_.isOk() && nextPixelRow_ != ctx_.preview.height)
    status_ = Status::runtime("PNG encoding failed: " + std::to_string(nextPixelRow_) + " of the image's " +
                              std::to_string(ctx_.preview.height) + " rows given");
  if (status_.isOk()) status_ = file_.append(pngTail(adler_));
  if (status_.isOk()) {
    bool written = false;
    status_ = ctx_.keepUnchangedFiles ? file_.commitIfChanged(&written) : file_.commit();
  }
  return status_;
}

void PreviewStream::addBand(const PngBand& band) {
  if (!status_.isOk()) return;
  adler_ = combinePngAdler(adler_, band);
  status_ = file_.append(band.idat);
}

void PreviewStream::addRows(int count) {
  if (!status_.isOk() || count <= 0) return;
  PngBand band;
  status_ = encodePngBand(band_.data(), ctx_.preview.width, count, &band);
  addBand(band);
}

void PreviewStream::emitBlackUpTo(int row) {
  if (row <= nextPixelRow_ || !status_.isOk()) return;
  band_.assign(static_cast<std::size_t>(row - nextPixelRow_) * ctx_.preview.width * 3, 0);
  addRows(row - nextPixelRow_);
  nextPixelRow_ = row;
}

void PreviewStream::emitTileRow(int64_t tileRow) {
  const PreviewGrid& g = ctx_.preview;
  const Rect core = ctx_.coreGround({tileRow, 0});
  const auto [first, end] = previewRows(g, core.ymin, core.ymax);
  emitBlackUpTo(first);
  if (end <= nextPixelRow_ || !status_.isOk()) return;
  const int y0 = nextPixelRow_;
  // The band kept from its patches, when none was written since.
  const std::filesystem::path bandPath = previewBandPath(ctx_.outDir, tileRow);
  std::string kept;
  PngBand band;
  if (readFile(bandPath, &kept).isOk() && unpackPngBand(kept, &band) && band.rows == end - y0 &&
      band.rawBytes == static_cast<uint64_t>(band.rows) * (1 + static_cast<uint64_t>(g.width) * 3)) {
    addBand(band);
    nextPixelRow_ = end;
    return;
  }
  band_.assign(static_cast<std::size_t>(end - y0) * g.width * 3, 0);
  std::string bytes;
  for (int64_t col = 0; col < ctx_.plan.Nw; ++col) {
    const auto path = ctx_.outDir / ".landmesh" / "preview" / (TileKey{tileRow, col}.name() + ".patch");
    PreviewPatch p;
    if (!std::filesystem::exists(path) || !readFile(path, &bytes).isOk() || !decodePatch(bytes, &p)) continue;
    for (int j = 0; j < p.h; ++j) {
      const int row = p.y0 + j;
      if (row < y0 || row >= end || p.x0 + p.w > g.width) continue;
      std::memcpy(band_.data() + (static_cast<std::size_t>(row - y0) * g.width + p.x0) * 3,
                  p.rgb.data() + static_cast<std::size_t>(j) * p.w * 3, static_cast<std::size_t>(p.w) * 3);
    }
  }
  if (status_.isOk()) status_ = encodePngBand(band_.data(), g.width, end - y0, &band);
  if (status_.isOk()) status_ = writeFileAtomic(bandPath, ctx_.tmpDir, packPngBand(band));
  addBand(band);
  nextPixelRow_ = end;
}

}  // namespace landmesh
