#include "landmesh/pipeline/tile_hashes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>

#include "landmesh/io/atomic_file.hpp"

namespace landmesh {
namespace {

template <class T>
uint64_t hashOf(const std::vector<T>& v) {
  return checksum64(std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)));
}

uint64_t combine(uint64_t h, uint64_t part) { return h ^ (part + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2)); }

}  // namespace

uint64_t gridInputsHash(const HeightGrid& grid) {
  static_assert(sizeof(Rgb) == 3 * sizeof(float), "colours hashed as packed floats");
  return combine(combine(0, hashOf(grid.z)), hashOf(grid.colors));
}

uint64_t withTextureHash(uint64_t gridHash, const std::vector<uint8_t>& rgb) { return combine(gridHash, hashOf(rgb)); }

uint64_t withBudgetHash(uint64_t gridHash, const TileBudget& budget) {
  uint64_t bound = 0;
  std::memcpy(&bound, &budget.bound, sizeof bound);
  return combine(combine(gridHash, static_cast<uint64_t>(budget.triangles)), bound);
}

uint64_t seamSideHash(const std::vector<SeamPoint>& side) {
  // Field by field: a struct's padding bytes are not part of its value.
  std::string bytes;
  bytes.reserve(side.size() * 41);
  auto put = [&](double v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); };
  for (const SeamPoint& p : side) {
    put(p.position.x), put(p.position.y), put(p.position.z), put(p.slideMin), put(p.slideMax);
    bytes.push_back(p.connectedToNext ? 1 : 0);
  }
  return checksum64(bytes);
}

TileFootprint tileReadFootprint(const RunContext& ctx, TileKey key) {
  constexpr int64_t kMargin = 2;
  const PixelRect w = ctx.plan.meshWindow(key);
  const int64_t px = ctx.config.fillHoles;
  const PixelRect wide{std::max<int64_t>(0, w.x0 - px), std::max<int64_t>(0, w.y0 - px),
                       std::min(ctx.plan.Ws, w.x1 + px), std::min(ctx.plan.Hs, w.y1 + px)};
  const RasterFrame& f = ctx.frame;
  TileFootprint out;
  out.dsm = {std::max<int64_t>(0, wide.x0 * f.s - kMargin), std::max<int64_t>(0, wide.y0 * f.s - kMargin),
             std::min(f.W, wide.x1 * f.s + kMargin), std::min(f.H, wide.y1 * f.s + kMargin)};
  if (!ctx.ortho) return out;
  const RasterInfo& o = *ctx.ortho;
  // The window's ground (raster frame metres) in the orthophoto's pixels.
  const double x0 = (ctx.dsm.west() + f.edgeX(wide.x0) - o.west()) / o.pixelWidth();
  const double x1 = (ctx.dsm.west() + f.edgeX(wide.x1) - o.west()) / o.pixelWidth();
  const double y0 = (o.north() - (ctx.dsm.south() + f.edgeY(wide.y0))) / o.pixelHeight();
  const double y1 = (o.north() - (ctx.dsm.south() + f.edgeY(wide.y1))) / o.pixelHeight();
  auto clampTo = [](double v, int64_t size) {
    return static_cast<int64_t>(std::clamp(v, 0.0, static_cast<double>(size)));
  };
  out.ortho = {clampTo(std::floor(std::min(x0, x1)) - kMargin, o.width),
               clampTo(std::floor(std::min(y0, y1)) - kMargin, o.height),
               clampTo(std::ceil(std::max(x0, x1)) + kMargin, o.width),
               clampTo(std::ceil(std::max(y0, y1)) + kMargin, o.height)};
  return out;
}

Status tileInputHash(const RunContext& ctx, TileReader& reader, TileKey key, uint64_t* hash) {
  DenseTile tile;
  tile.result.key = key;
  readStage(ctx, reader, tile);
  if (!tile.result.status.isOk()) return tile.result.status;
  uint64_t h = tile.result.inputHash;  // the read stage's (with --ratio, the tile's share too)
  if (ctx.ortho) {
    const Rect core = ctx.coreGround(key);
    const auto [w, ht] = textureSize(*ctx.ortho, core);
    std::vector<uint8_t> rgb;
    const Status s = reader.readTexture(core, w, ht, &rgb);
    if (!s.isOk()) return s.withContext("tile " + key.name());
    h = withTextureHash(h, rgb);
  }
  *hash = h;
  return Status::ok();
}

}  // namespace landmesh
