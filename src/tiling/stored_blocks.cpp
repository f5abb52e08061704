#include "landmesh/tiling/stored_blocks.hpp"

#include <cpl_string.h>
#include <cpl_vsi.h>
#include <gdal_priv.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "landmesh/io/atomic_file.hpp"

namespace landmesh {
namespace {

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
struct FileCloser {
  void operator()(VSILFILE* f) const { VSIFCloseL(f); }
};

// Compressions whose blocks alone decide the decoded pixels (JPEG's tables,
// for one, live in the file's header).
bool selfContained(const std::string& compression) {
  static const char* kOk[] = {"", "NONE", "DEFLATE", "LZW", "ZSTD", "PACKBITS", "LZMA", "LERC", "LERC_DEFLATE",
                              "LERC_ZSTD"};
  for (const char* c : kOk)
    if (compression == c) return true;
  return false;
}

std::string itemOr(const char* value) { return value ? value : ""; }

// What decides the decoded pixels besides the blocks' bytes; empty when the
// blocks cannot be read as stored.
std::string layoutOf(GDALDataset& ds, int bands, const std::string& byteOrder) {
  if (!ds.GetDriver() || std::string(ds.GetDriver()->GetDescription()) != "GTiff") return "";
  if (ds.GetRasterCount() < bands) return "";
  const std::string compression = itemOr(ds.GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE"));
  if (!selfContained(compression)) return "";
  std::string layout = "GTiff " + byteOrder + " " + std::to_string(ds.GetRasterXSize()) + "x" +
                       std::to_string(ds.GetRasterYSize()) + " bands " + std::to_string(ds.GetRasterCount()) +
                       " compression " + compression + " interleave " +
                       itemOr(ds.GetMetadataItem("INTERLEAVE", "IMAGE_STRUCTURE")) + " predictor " +
                       itemOr(ds.GetMetadataItem("PREDICTOR", "IMAGE_STRUCTURE"));
  for (int b = 1; b <= bands; ++b) {
    GDALRasterBand* band = ds.GetRasterBand(b);
    if (band->GetOverviewCount() > 0) return "";
    const int mask = band->GetMaskFlags();
    if (mask != GMF_ALL_VALID && mask != GMF_NODATA) return "";
    int bw = 0, bh = 0, hasNodata = 0;
    band->GetBlockSize(&bw, &bh);
    const double nodata = band->GetNoDataValue(&hasNodata);
    char numbers[160];
    std::snprintf(numbers, sizeof numbers, " | %s block %dx%d nodata %d %a scale %a offset %a",
                  GDALGetDataTypeName(band->GetRasterDataType()), bw, bh, hasNodata, nodata, band->GetScale(),
                  band->GetOffset());
    layout += numbers;
    layout += " colour " + std::to_string(static_cast<int>(band->GetColorInterpretation())) + " bits " +
              itemOr(band->GetMetadataItem("NBITS", "IMAGE_STRUCTURE")) + " " +
              itemOr(band->GetMetadataItem("PIXELTYPE", "IMAGE_STRUCTURE"));
  }
  return layout;
}

}  // namespace

Status hashStoredBlocks(const std::string& path, const std::string& option, int bands, StoredBlocks* out) {
  *out = StoredBlocks();
  std::unique_ptr<VSILFILE, FileCloser> file(VSIFOpenL(path.c_str(), "rb"));
  if (!file) return Status::runtime(option + " " + path + ": cannot open");
  char magic[2] = {0, 0};
  if (VSIFReadL(magic, 1, 2, file.get()) != 2) return Status::ok();  // not a TIFF: not usable
  const std::string byteOrder(magic, 2);
  if (byteOrder != "II" && byteOrder != "MM") return Status::ok();
  std::unique_ptr<GDALDataset, DatasetCloser> ds(
      GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!ds) return Status::ok();
  const std::string layout = layoutOf(*ds, bands, byteOrder);
  if (layout.empty()) return Status::ok();
  int bw = 0, bh = 0;
  ds->GetRasterBand(1)->GetBlockSize(&bw, &bh);
  StoredBlocks blocks;
  blocks.width = ds->GetRasterXSize();
  blocks.height = ds->GetRasterYSize();
  blocks.blockWidth = bw;
  blocks.blockHeight = bh;
  if (bw <= 0 || bh <= 0) return Status::ok();
  blocks.hashes.reserve(static_cast<std::size_t>(blocks.across() * blocks.down()));
  std::string bytes, all;
  for (int64_t by = 0; by < blocks.down(); ++by)
    for (int64_t bx = 0; bx < blocks.across(); ++bx) {
      // Every band's block (one and the same when pixel-interleaved), each
      // hashed with its size; a sparse block (never written) has none.
      all.clear();
      vsi_l_offset last = 0;
      const std::string name = std::to_string(bx) + "_" + std::to_string(by);
      for (int b = 1; b <= bands; ++b) {
        GDALRasterBand* band = ds->GetRasterBand(b);
        const char* offset = band->GetMetadataItem(("BLOCK_OFFSET_" + name).c_str(), "TIFF");
        const char* size = band->GetMetadataItem(("BLOCK_SIZE_" + name).c_str(), "TIFF");
        if (!offset || !size) {
          all += "sparse;";
          continue;
        }
        const vsi_l_offset at = std::strtoull(offset, nullptr, 10);
        const std::size_t n = static_cast<std::size_t>(std::strtoull(size, nullptr, 10));
        if (b > 1 && at == last) continue;
        last = at;
        bytes.resize(n);
        if (VSIFSeekL(file.get(), at, SEEK_SET) != 0 || VSIFReadL(bytes.data(), 1, n, file.get()) != n)
          return Status::runtime(option + " " + path + ": cannot read the stored block " + name + " of band " +
                                 std::to_string(b));
        all += std::to_string(n) + ":" + std::to_string(checksum64(bytes)) + ";";
      }
      blocks.hashes.push_back(checksum64(all));
    }
  blocks.layout = layout;
  *out = std::move(blocks);
  return Status::ok();
}

std::vector<PixelRect> changedBlockRects(const StoredBlocks& before, const StoredBlocks& now) {
  std::vector<PixelRect> rects;
  for (int64_t by = 0; by < now.down(); ++by)
    for (int64_t bx = 0; bx < now.across(); ++bx) {
      const std::size_t k = static_cast<std::size_t>(by * now.across() + bx);
      if (before.hashes[k] == now.hashes[k]) continue;
      rects.push_back({bx * now.blockWidth, by * now.blockHeight, std::min(now.width, (bx + 1) * now.blockWidth),
                       std::min(now.height, (by + 1) * now.blockHeight)});
    }
  return rects;
}

bool touchesAny(const PixelRect& r, const std::vector<PixelRect>& rects) {
  for (const PixelRect& b : rects)
    if (r.x0 < b.x1 && b.x0 < r.x1 && r.y0 < b.y1 && b.y0 < r.y1) return true;
  return false;
}

}  // namespace landmesh
