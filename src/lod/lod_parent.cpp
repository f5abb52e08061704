#include "landmesh/lod/lod_parent.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/stitch/refine_vertical_error.hpp"

namespace landmesh {
namespace {

// Parent heights: every child's samples in place.
HeightGrid parentGrid(const std::vector<const LodPiece*>& children, const LodParentSpec& spec) {
  HeightGrid g;
  g.width = static_cast<int>(spec.core.width());
  g.height = static_cast<int>(spec.core.height());
  g.xs.assign(static_cast<std::size_t>(g.width), 0.0);
  g.ys.assign(static_cast<std::size_t>(g.height), 0.0);
  g.z.assign(static_cast<std::size_t>(g.width) * g.height, std::numeric_limits<float>::quiet_NaN());
  for (const LodPiece* c : children) {
    for (int i = 0; i < c->pw; ++i) {
      const int64_t gi = c->px0 + i - spec.core.x0;
      if (gi >= 0 && gi < g.width) g.xs[static_cast<std::size_t>(gi)] = c->xs[static_cast<std::size_t>(i)];
    }
    for (int j = 0; j < c->ph; ++j) {
      const int64_t gj = c->py0 + j - spec.core.y0;
      if (gj < 0 || gj >= g.height) continue;
      g.ys[static_cast<std::size_t>(gj)] = c->ys[static_cast<std::size_t>(j)];
      for (int i = 0; i < c->pw; ++i) {
        const int64_t gi = c->px0 + i - spec.core.x0;
        if (gi >= 0 && gi < g.width)
          g.z[g.index(static_cast<int>(gi), static_cast<int>(gj))] = c->z[static_cast<std::size_t>(j) * c->pw + i];
      }
    }
  }
  return g;
}

// The parent texture: every texel takes the child texel under its centre
// (the children's textures are already at the parent's resolution).
std::vector<uint8_t> parentTexture(const std::vector<const LodPiece*>& children, const LodParentSpec& spec) {
  const int W = spec.textureW, H = spec.textureH;
  std::vector<uint8_t> rgb(static_cast<std::size_t>(W) * H * 3, 0);
  const Rect& p = spec.coreGround;
  for (int j = 0; j < H; ++j) {
    const double y = p.ymax - (j + 0.5) / H * (p.ymax - p.ymin);
    for (int i = 0; i < W; ++i) {
      const double x = p.xmin + (i + 0.5) / W * (p.xmax - p.xmin);
      for (const LodPiece* c : children) {
        const Rect& r = c->core;
        if (c->rgb.empty() || x < r.xmin || x > r.xmax || y < r.ymin || y > r.ymax) continue;
        const int ci = std::clamp(static_cast<int>((x - r.xmin) / (r.xmax - r.xmin) * c->tw), 0, c->tw - 1);
        const int cj = std::clamp(static_cast<int>((r.ymax - y) / (r.ymax - r.ymin) * c->th), 0, c->th - 1);
        std::memcpy(&rgb[(static_cast<std::size_t>(j) * W + i) * 3],
                    &c->rgb[(static_cast<std::size_t>(cj) * c->tw + ci) * 3], 3);
        break;
      }
    }
  }
  return rgb;
}

}  // namespace

std::vector<uint8_t> halveImage(const uint8_t* rgb, int w, int h, int* outW, int* outH) {
  const int hw = (w + 1) / 2, hh = (h + 1) / 2;
  std::vector<uint8_t> out(static_cast<std::size_t>(hw) * hh * 3);
  for (int j = 0; j < hh; ++j)
    for (int i = 0; i < hw; ++i)
      for (int ch = 0; ch < 3; ++ch) {
        int s = 0, n = 0;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di) {
            const int x = 2 * i + di, y = 2 * j + dj;
            if (x >= w || y >= h) continue;
            s += rgb[(static_cast<std::size_t>(y) * w + x) * 3 + ch];
            ++n;
          }
        out[(static_cast<std::size_t>(j) * hw + i) * 3 + ch] = static_cast<uint8_t>((s + n / 2) / n);
      }
  *outW = hw;
  *outH = hh;
  return out;
}

LodPiece makeLodPiece(TileKey key, TileMesh mesh, const HeightGrid& grid, int64_t gridX0, int64_t gridY0,
                      const PixelRect& core, const Rect& coreGround, const uint8_t* rgb, int tw, int th) {
  LodPiece p;
  p.key = key;
  p.mesh = std::move(mesh);
  p.mesh.colors.clear();
  p.core = coreGround;
  // Parent pixel i samples pixel 2i: those with 2i in [x0, x1).
  p.px0 = (core.x0 + 1) >> 1;
  p.py0 = (core.y0 + 1) >> 1;
  p.pw = static_cast<int>(((core.x1 + 1) >> 1) - p.px0);
  p.ph = static_cast<int>(((core.y1 + 1) >> 1) - p.py0);
  p.z.assign(static_cast<std::size_t>(p.pw) * p.ph, std::numeric_limits<float>::quiet_NaN());
  p.xs.resize(static_cast<std::size_t>(p.pw));
  p.ys.resize(static_cast<std::size_t>(p.ph));
  auto inGrid = [&](int64_t x, int64_t y) { return x >= 0 && y >= 0 && x < grid.width && y < grid.height; };
  for (int j = 0; j < p.ph; ++j) {
    const int64_t gj = 2 * (p.py0 + j) - gridY0;
    for (int i = 0; i < p.pw; ++i) {
      const int64_t gi = 2 * (p.px0 + i) - gridX0;
      if (!inGrid(gi, gj)) continue;
      p.xs[static_cast<std::size_t>(i)] = grid.xs[static_cast<std::size_t>(gi)];
      p.ys[static_cast<std::size_t>(j)] = grid.ys[static_cast<std::size_t>(gj)];
      p.z[static_cast<std::size_t>(j) * p.pw + i] = grid.at(static_cast<int>(gi), static_cast<int>(gj));
    }
  }
  if (rgb && tw > 0 && th > 0) p.rgb = halveImage(rgb, tw, th, &p.tw, &p.th);
  return p;
}

std::vector<SeamLine> lodBorderLines(const TileMesh& mesh, const Rect& coreGround, bool west, bool east, bool north,
                                     bool south) {
  double xmin = coreGround.xmin, xmax = coreGround.xmax, ymin = coreGround.ymin, ymax = coreGround.ymax;
  if (!mesh.positions.empty()) {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (const Vec3& p : mesh.positions) {
      lo[0] = std::min(lo[0], p.x), hi[0] = std::max(hi[0], p.x);
      lo[1] = std::min(lo[1], p.y), hi[1] = std::max(hi[1], p.y);
    }
    if (!west) xmin = lo[0];
    if (!east) xmax = hi[0];
    if (!south) ymin = lo[1];
    if (!north) ymax = hi[1];
  }
  return {{true, xmin}, {true, xmax}, {false, ymax}, {false, ymin}};
}

TileMesh weldMeshes(const std::vector<const TileMesh*>& meshes) {
  TileMesh out;
  std::unordered_map<Vec3, uint32_t, PositionHash> index;
  std::size_t total = 0;
  for (const TileMesh* m : meshes) total += m->positions.size();
  index.reserve(total);
  std::vector<uint32_t> map;
  for (const TileMesh* m : meshes) {
    map.resize(m->positions.size());
    for (std::size_t v = 0; v < m->positions.size(); ++v) {
      auto [it, fresh] = index.emplace(m->positions[v], static_cast<uint32_t>(out.positions.size()));
      if (fresh) out.positions.push_back(m->positions[v]);
      map[v] = it->second;
    }
    for (Tri t : m->triangles) {
      for (uint32_t& w : t.v) w = map[w];
      out.triangles.push_back(t);
    }
  }
  return out;
}

LodParent buildLodParent(std::vector<const LodPiece*> children, const LodParentSpec& spec) {
  std::sort(children.begin(), children.end(), [](const LodPiece* a, const LodPiece* b) {
    return a->key.row != b->key.row ? a->key.row < b->key.row : a->key.col < b->key.col;
  });
  LodParent out;
  std::vector<const TileMesh*> meshes;
  for (const LodPiece* c : children) {
    meshes.push_back(&c->mesh);
    out.trianglesMerged += static_cast<int64_t>(c->mesh.triangles.size());
  }
  out.grid = parentGrid(children, spec);
  TileMesh mesh = weldMeshes(meshes);
  // The border goes first, with half the bound (the triangles that lean on
  // it get the rest), hole outlines within one of the level's pixels; then
  // the interior with the border locked.
  const std::vector<SeamLine> lines = lodBorderLines(mesh, spec.coreGround, spec.west, spec.east, spec.north, spec.south);
  const GridFrame frame = GridFrame::of(out.grid);
  out.border = simplifyBorderLines(mesh, lines, 0.5 * spec.maxError, std::max(frame.dx, frame.dy));
  SimplifyOptions so = spec.simplify;
  so.maxError = spec.maxError;
  so.ratio = 0;
  so.bulkStage = BulkStage::kOff;
  so.bordersSlide = false;
  mesh = simplifyTile(out.grid, std::move(mesh), so);
  const RefineStats refined = refineToMaxError(mesh, out.grid, spec.coreGround, spec.maxError);
  out.refined = refined.inserted;
  out.unfixable = refined.unfixable;
  out.error = measureVerticalError(mesh, out.grid, spec.coreGround);
  out.mesh = std::move(mesh);
  if (spec.textureW > 0 && spec.textureH > 0) {
    bool any = false;
    for (const LodPiece* c : children) any = any || !c->rgb.empty();
    if (any) out.rgb = parentTexture(children, spec);
  }
  return out;
}

}  // namespace landmesh
