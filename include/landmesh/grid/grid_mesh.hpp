// Step 2 of the method: the regular grid mesh of one tile window.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

// One vertex per valid sampled pixel centre (row-major order), positions
// (grid.xs[i], grid.ys[j], z) in the raster frame, colours copied when the
// grid has them. Every cell whose four corners are valid is split along its
// shorter 3D diagonal (ties: north-west to south-east); a cell with exactly
// three valid corners gives the one triangle on them; fewer give nothing, so
// no triangle touches an invalid height. Triangles are counter-clockwise seen
// from above, in row-major cell order. Never fails, never throws except on
// allocation failure.
TileMesh buildGridMesh(const HeightGrid& grid);

// The triangles of buildGridMesh(grid), in its order, without building the
// mesh: f(tri, pixels) for each, tri its vertex indices in that mesh and
// pixels[k] the grid index (grid.index(col, row)) of vertex tri.v[k].
// Memory: two rows of indices.
template <class F>
void forEachGridTriangle(const HeightGrid& g, F&& f) {
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  if (g.width < 2 || g.height < 2) return;
  std::vector<uint32_t> north(g.width), south(g.width);
  uint32_t next = 0;
  auto number = [&](int j, std::vector<uint32_t>& row) {
    for (int i = 0; i < g.width; ++i) row[i] = std::isnan(g.z[g.index(i, j)]) ? kNone : next++;
  };
  number(0, north);
  for (int j = 0; j + 1 < g.height; ++j) {
    number(j + 1, south);
    for (int i = 0; i + 1 < g.width; ++i) {
      // a = NW, b = NE, c = SW, d = SE (row j is north of row j + 1).
      const uint32_t a = north[i], b = north[i + 1], c = south[i], d = south[i + 1];
      const uint32_t pa = uint32_t(g.index(i, j)), pb = pa + 1, pc = uint32_t(g.index(i, j + 1)), pd = pc + 1;
      const int valid = (a != kNone) + (b != kNone) + (c != kNone) + (d != kNone);
      if (valid < 3) continue;
      if (valid == 3) {
        if (a == kNone) f(Tri{{b, c, d}}, std::array<uint32_t, 3>{pb, pc, pd});
        else if (b == kNone) f(Tri{{a, c, d}}, std::array<uint32_t, 3>{pa, pc, pd});
        else if (c == kNone) f(Tri{{a, d, b}}, std::array<uint32_t, 3>{pa, pd, pb});
        else f(Tri{{a, c, b}}, std::array<uint32_t, 3>{pa, pc, pb});
        continue;
      }
      const double zad = std::fabs(double(g.z[pa]) - double(g.z[pd]));
      const double zbc = std::fabs(double(g.z[pb]) - double(g.z[pc]));
      if (zad <= zbc) {  // horizontal extents of both diagonals are equal
        f(Tri{{a, c, d}}, std::array<uint32_t, 3>{pa, pc, pd});
        f(Tri{{a, d, b}}, std::array<uint32_t, 3>{pa, pd, pb});
      } else {
        f(Tri{{a, c, b}}, std::array<uint32_t, 3>{pa, pc, pb});
        f(Tri{{b, c, d}}, std::array<uint32_t, 3>{pb, pc, pd});
      }
    }
    north.swap(south);
  }
}

// Whether a point (metres) belongs to a tile's core counted half-open, x in
// [xmin, xmax) and y in (ymin, ymax], so that neighbouring cores share
// nothing: the rule by which a grid triangle (by its centroid) is a tile's.
inline bool inCoreHalfOpen(const Rect& core, double x, double y) {
  return x >= core.xmin && x < core.xmax && y > core.ymin && y <= core.ymax;
}

// The triangles of buildGridMesh(g) whose centroid is in `core`
// (inCoreHalfOpen): a tile's share of the raster's grid triangles (the
// report's triangles_in).
inline int64_t gridTrianglesInCore(const HeightGrid& g, const Rect& core) {
  const uint32_t w = uint32_t(g.width);
  int64_t n = 0;
  forEachGridTriangle(g, [&](const Tri&, const std::array<uint32_t, 3>& p) {
    n += inCoreHalfOpen(core, (g.xs[p[0] % w] + g.xs[p[1] % w] + g.xs[p[2] % w]) / 3.0,
                        (g.ys[p[0] / w] + g.ys[p[1] / w] + g.ys[p[2] / w]) / 3.0);
  });
  return n;
}

}  // namespace landmesh
