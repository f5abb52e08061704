#include "landmesh/tiling/tile_plan.hpp"

#include <algorithm>

namespace landmesh {
namespace {

int64_t ceilDiv(int64_t a, int64_t b) { return (a + b - 1) / b; }

}  // namespace

Status makeTilePlan(int64_t W, int64_t H, const TilingParams& params, TilePlan* out) {
  if (W < 1 || H < 1) return Status::badInput("raster has no pixels (" + std::to_string(W) + " x " + std::to_string(H) + ")");
  if (params.tileSize < 1) return Status::badInput("--tile-size must be at least 1 pixel, got " + std::to_string(params.tileSize));
  if (params.sampling < 1) return Status::badInput("--sampling must be at least 1, got " + std::to_string(params.sampling));
  if (params.overlap < 0) return Status::badInput("--overlap must not be negative, got " + std::to_string(params.overlap));
  TilePlan p;
  p.W = W;
  p.H = H;
  p.params = params;
  const int64_t s = params.sampling;
  const int64_t mu = params.overlap;
  p.Cs = ceilDiv(params.tileSize, s);
  if (mu > p.Cs / 2) {
    return Status::badInput("--overlap " + std::to_string(mu) + " is larger than half a tile (Cs/2 = " +
                            std::to_string(p.Cs / 2) + " sampled pixels)");
  }
  p.Ws = ceilDiv(W, s);
  p.Hs = ceilDiv(H, s);
  p.Nw = ceilDiv(p.Ws, p.Cs);
  p.Nh = ceilDiv(p.Hs, p.Cs);
  p.C0 = p.Cs + 2 * mu;
  p.C1 = p.Cs + mu;
  p.C2 = p.Ws - p.Cs * (p.Nw - 1) + mu;
  p.C3 = p.Hs - p.Cs * (p.Nh - 1) + mu;
  *out = p;
  return Status::ok();
}

PixelRect TilePlan::core(TileKey k) const {
  return {k.col * Cs, k.row * Cs, std::min(Ws, (k.col + 1) * Cs), std::min(Hs, (k.row + 1) * Cs)};
}

namespace {
PixelRect grow(const TilePlan& p, TileKey k, int64_t mu) {
  PixelRect r = p.core(k);
  if (p.hasWest(k)) r.x0 = std::max<int64_t>(0, r.x0 - mu);
  if (p.hasEast(k)) r.x1 = std::min(p.Ws, r.x1 + mu);
  if (p.hasNorth(k)) r.y0 = std::max<int64_t>(0, r.y0 - mu);
  if (p.hasSouth(k)) r.y1 = std::min(p.Hs, r.y1 + mu);
  return r;
}
}  // namespace

PixelRect TilePlan::window(TileKey k) const { return grow(*this, k, params.overlap); }

PixelRect TilePlan::meshWindow(TileKey k) const { return grow(*this, k, std::max<int64_t>(1, params.overlap)); }

PixelRect TilePlan::toOriginal(const PixelRect& r) const {
  const int64_t s = params.sampling;
  return {r.x0 * s, r.y0 * s, std::min(W, r.x1 * s), std::min(H, r.y1 * s)};
}

}  // namespace landmesh
