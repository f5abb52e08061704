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

// One corner of a grid triangle: pixel column and row, its grid index
// (grid.index(col, row)) and its vertex index in buildGridMesh's numbering.
struct GridCorner {
  int col, row;
  uint32_t pixel, vertex;
};

// How one grid cell is triangulated, from its corners' validity and
// heights: a = NW, b = NE, c = SW, d = SE (row j is north of row j + 1).
// Four valid corners: two triangles along the diagonal of the smaller height
// difference (a-d on a tie; both diagonals have the same horizontal
// extent); three: the one triangle over them; fewer: none.
enum class CellSplit : uint8_t {
  kNone,
  kBCD, kACD, kADB, kACB,  // three valid corners (a, b, c or d missing): that triangle
  kAD,                     // (a, c, d), (a, d, b)
  kBC,                     // (a, c, b), (b, c, d)
};
inline CellSplit cellSplit(bool va, bool vb, bool vc, bool vd, float za, float zb, float zc, float zd) {
  const int valid = va + vb + vc + vd;
  if (valid < 3) return CellSplit::kNone;
  if (valid == 3) return !va ? CellSplit::kBCD : !vb ? CellSplit::kACD : !vc ? CellSplit::kADB : CellSplit::kACB;
  return std::fabs(double(za) - double(zd)) <= std::fabs(double(zb) - double(zc)) ? CellSplit::kAD : CellSplit::kBC;
}

// The corners (0 = a, 1 = b, 2 = c, 3 = d) of the split's triangles,
// counter-clockwise seen from above; returns their count.
using CellTriangle = std::array<uint8_t, 3>;
inline int cellTriangles(CellSplit split, CellTriangle out[2]) {
  switch (split) {
    case CellSplit::kBCD: out[0] = {1, 2, 3}; return 1;
    case CellSplit::kACD: out[0] = {0, 2, 3}; return 1;
    case CellSplit::kADB: out[0] = {0, 3, 1}; return 1;
    case CellSplit::kACB: out[0] = {0, 2, 1}; return 1;
    case CellSplit::kAD: out[0] = {0, 2, 3}, out[1] = {0, 3, 1}; return 2;
    case CellSplit::kBC: out[0] = {0, 2, 1}, out[1] = {1, 2, 3}; return 2;
    default: return 0;
  }
}

// The triangles of buildGridMesh(grid), in its order, without building the
// mesh: f(corners) for each, corners[k] the column, row, grid index and
// vertex of the triangle's k-th vertex (counter-clockwise seen from above). Rows arrive in
// order: every triangle of cell row j before any of row j + 1. Memory: two
// rows of indices.
template <class F>
void forEachGridTriangleCorners(const HeightGrid& g, F&& f) {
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
    const float* zn = &g.z[g.index(0, j)];
    const float* zs = &g.z[g.index(0, j + 1)];
    for (int i = 0; i + 1 < g.width; ++i) {
      const uint32_t pa = uint32_t(g.index(i, j)), pc = uint32_t(g.index(i, j + 1));
      const GridCorner a{i, j, pa, north[i]}, b{i + 1, j, pa + 1, north[i + 1]};
      const GridCorner c{i, j + 1, pc, south[i]}, d{i + 1, j + 1, pc + 1, south[i + 1]};
      switch (cellSplit(a.vertex != kNone, b.vertex != kNone, c.vertex != kNone, d.vertex != kNone, zn[i],
                        zn[i + 1], zs[i], zs[i + 1])) {
        case CellSplit::kBCD: f(std::array<GridCorner, 3>{b, c, d}); break;
        case CellSplit::kACD: f(std::array<GridCorner, 3>{a, c, d}); break;
        case CellSplit::kADB: f(std::array<GridCorner, 3>{a, d, b}); break;
        case CellSplit::kACB: f(std::array<GridCorner, 3>{a, c, b}); break;
        case CellSplit::kAD:
          f(std::array<GridCorner, 3>{a, c, d});
          f(std::array<GridCorner, 3>{a, d, b});
          break;
        case CellSplit::kBC:
          f(std::array<GridCorner, 3>{a, c, b});
          f(std::array<GridCorner, 3>{b, c, d});
          break;
        default: break;
      }
    }
    north.swap(south);
  }
}

// The same triangles as f(tri, pixels): tri their vertex indices in
// buildGridMesh(grid) and pixels[k] the grid index (grid.index(col, row)) of
// vertex tri.v[k].
template <class F>
void forEachGridTriangle(const HeightGrid& g, F&& f) {
  forEachGridTriangleCorners(g, [&](const std::array<GridCorner, 3>& c) {
    f(Tri{{c[0].vertex, c[1].vertex, c[2].vertex}}, std::array<uint32_t, 3>{c[0].pixel, c[1].pixel, c[2].pixel});
  });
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
// A triangle's centroid lies a third of the cell's width and height inside
// its cell (its corners span both columns and both rows), so a cell within
// the core's closed rectangle has all its triangles in, one outside it
// none, whatever the diagonal; only the cells on the core's lines are
// tested triangle by triangle, with forEachGridTriangleCorners' triangles
// and corner order (the same sums).
inline int64_t gridTrianglesInCore(const HeightGrid& g, const Rect& core) {
  if (g.width < 2 || g.height < 2) return 0;
  const double* xs = g.xs.data();
  const double* ys = g.ys.data();
  int64_t n = 0;
  for (int j = 0; j + 1 < g.height; ++j) {
    const float* zn = &g.z[g.index(0, j)];
    const float* zs = &g.z[g.index(0, j + 1)];
    const double yn = ys[j], ysouth = ys[j + 1];
    if (yn <= core.ymin || ysouth >= core.ymax) continue;  // the whole row of cells is outside
    const bool rowInside = ysouth >= core.ymin && yn <= core.ymax;
    for (int i = 0; i + 1 < g.width; ++i) {
      const double xw = xs[i], xe = xs[i + 1];
      if (xe <= core.xmin || xw >= core.xmax) continue;
      const bool va = !std::isnan(zn[i]), vb = !std::isnan(zn[i + 1]), vc = !std::isnan(zs[i]), vd = !std::isnan(zs[i + 1]);
      if (rowInside && xw >= core.xmin && xe <= core.xmax) {  // cellSplit's count: 2 for 4 valid corners, 1 for 3
        const int valid = va + vb + vc + vd;
        n += valid == 4 ? 2 : valid == 3 ? 1 : 0;
        continue;
      }
      CellTriangle tri[2];
      const int count = cellTriangles(cellSplit(va, vb, vc, vd, zn[i], zn[i + 1], zs[i], zs[i + 1]), tri);
      const double cx[4] = {xw, xe, xw, xe}, cy[4] = {yn, yn, ysouth, ysouth};
      for (int k = 0; k < count; ++k) {
        const CellTriangle& t = tri[k];
        n += inCoreHalfOpen(core, (cx[t[0]] + cx[t[1]] + cx[t[2]]) / 3.0, (cy[t[0]] + cy[t[1]] + cy[t[2]]) / 3.0);
      }
    }
  }
  return n;
}

// The number of triangles of buildGridMesh(g) (2 per cell of 4 valid
// corners, 1 per cell of 3), without walking them; *firstPixel (when given)
// is the grid index of the first corner of its first triangle, or
// unchanged when there is none.
inline int64_t gridTriangleCount(const HeightGrid& g, std::size_t* firstPixel = nullptr) {
  if (g.width < 2 || g.height < 2) return 0;
  int64_t n = 0;
  for (int j = 0; j + 1 < g.height; ++j) {
    const float* zn = &g.z[g.index(0, j)];
    const float* zs = &g.z[g.index(0, j + 1)];
    int west = !std::isnan(zn[0]) + !std::isnan(zs[0]);  // valid corners of the cell's west column
    for (int i = 0; i + 1 < g.width; ++i) {
      const int east = !std::isnan(zn[i + 1]) + !std::isnan(zs[i + 1]);
      const int valid = west + east;
      const int64_t add = valid == 4 ? 2 : valid == 3 ? 1 : 0;
      if (add > 0 && n == 0 && firstPixel)  // as forEachGridTriangleCorners: NW first unless it is nodata
        *firstPixel = !std::isnan(zn[i]) ? g.index(i, j) : g.index(i + 1, j);
      n += add;
      west = east;
    }
  }
  return n;
}

}  // namespace landmesh
