// Pixel-centre rasterisation of one triangle over a tile window's sampled
// grid, and the row kernels that compare a triangle's plane with the heights
// of one row. Shared by everything that measures a mesh against the pixels
// (the simplifier's exact vertical check, greedy insertion, the seam
// refinement, measureVerticalError), so that all of them visit the same
// pixel centres and interpolate each one with the same operations.
//
// Frame and units: the raster frame of core/mesh.hpp (metres); pixel
// centres are grid.xs[col], grid.ys[row] (row 0 north).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

// The regular spacing of a window's pixel centres: xs[i] ~ x0 + i dx,
// ys[j] ~ y0 - j dy (dx, dy > 0, metres). Only used to find index ranges;
// the positions tested are always the exact xs[i], ys[j].
struct GridFrame {
  double x0 = 0, dx = 1, y0 = 0, dy = 1;
  double invDx = 1, invDy = 1;  // 1 / dx, 1 / dy: the index guesses multiply
  int width = 0, height = 0;

  static GridFrame of(const HeightGrid& g) {
    GridFrame f;
    f.width = g.width;
    f.height = g.height;
    if (g.width > 0) f.x0 = g.xs.front();
    if (g.height > 0) f.y0 = g.ys.front();
    if (g.width > 1) f.dx = (g.xs.back() - g.xs.front()) / (g.width - 1);
    if (g.height > 1) f.dy = (g.ys.front() - g.ys.back()) / (g.height - 1);
    if (!(f.dx > 0)) f.dx = 1;
    if (!(f.dy > 0)) f.dy = 1;
    f.invDx = 1 / f.dx;
    f.invDy = 1 / f.dy;
    return f;
  }
};

// Whether the window's pixel centres are evenly spaced (to 1e-6 of a
// pixel): then decisions on the pixel lattice (column, row) are the ones the
// raster-frame positions would give. Not so for a clipped last block when
// sampling.
inline bool evenlySpacedCentres(const HeightGrid& g) {
  const int w = g.width, h = g.height;
  if (w < 2 || h < 2 || int(g.xs.size()) != w || int(g.ys.size()) != h) return false;
  const double dx = (g.xs.back() - g.xs.front()) / (w - 1), dy = (g.ys.front() - g.ys.back()) / (h - 1);
  if (!(dx > 0) || !(dy > 0)) return false;
  for (int i = 0; i < w; ++i)
    if (std::fabs(g.xs[i] - (g.xs.front() + i * dx)) > 1e-6 * dx) return false;
  for (int j = 0; j < h; ++j)
    if (std::fabs(g.ys[j] - (g.ys.front() - j * dy)) > 1e-6 * dy) return false;
  return true;
}

// The plane through a non-degenerate triangle: z(x, y) = z + gx (x - x) + gy (y - y).
struct TrianglePlane {
  double x = 0, y = 0, z = 0, gx = 0, gy = 0;
  double at(double px, double py) const { return z + gx * (px - x) + gy * (py - y); }
};

// Row kernels: the largest |surface - z[c]| over the columns c0..c1 of one
// row (0 when none is valid: NaN heights, nodata, never count), every pixel
// evaluated with the same operations in the same order as the scalar
// expression in the comment, two at a time where SSE2 is there (the largest
// of exactly the same numbers: the same result bit for bit). The build turns
// floating-point contraction off (CMakeLists.txt), so that no compiler may
// fuse the scalar expression into an FMA the vector one does not have.
namespace raster_detail {
#if defined(__SSE2__)
inline __m128d twoHeights(const float* z) {  // z[0], z[1] as doubles
  return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(z))));
}
inline double largerLane(__m128d m) {
  const double lo = _mm_cvtsd_f64(m), hi = _mm_cvtsd_f64(_mm_unpackhi_pd(m, m));
  return hi > lo ? hi : lo;
}
inline __m128d absMask() { return _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL)); }
// TrianglePlane::at on row y at two centres x: (z + gx (x - plane.x)) +
// gy (y - plane.y), the same operations in the same order.
struct TwoLanePlane {
  __m128d px, pz, gx, gyTerm;
  TwoLanePlane(const TrianglePlane& p, double y)
      : px(_mm_set1_pd(p.x)), pz(_mm_set1_pd(p.z)), gx(_mm_set1_pd(p.gx)), gyTerm(_mm_set1_pd(p.gy * (y - p.y))) {}
  __m128d at(__m128d x) const { return _mm_add_pd(_mm_add_pd(pz, _mm_mul_pd(gx, _mm_sub_pd(x, px))), gyTerm); }
};
#endif
}  // namespace raster_detail

// |(base + gx * xs[c]) - z[c]|
inline double rowMaxDeviation(const double* xs, const float* z, int c0, int c1, double base, double gx) {
  double worst = 0;
  int c = c0;
#if defined(__SSE2__)
  if (c1 > c0) {
    const __m128d vb = _mm_set1_pd(base), vg = _mm_set1_pd(gx), mask = raster_detail::absMask();
    __m128d m = _mm_setzero_pd();
    auto pair = [&](int k) {
      const __m128d d = _mm_sub_pd(_mm_add_pd(vb, _mm_mul_pd(vg, _mm_loadu_pd(xs + k))), raster_detail::twoHeights(z + k));
      m = _mm_max_pd(_mm_and_pd(d, mask), m);  // a NaN lane keeps m
    };
    for (; c < c1; c += 2) pair(c);
    pair(c1 - 1);  // the last two again: the odd one out, no tail loop (a maximum takes a pixel twice alike)
    return raster_detail::largerLane(m);
  }
#endif
  for (; c <= c1; ++c) {
    const double d = std::fabs(base + gx * xs[c] - double(z[c]));
    worst = d > worst ? d : worst;
  }
  return worst;
}

// |plane.at(xs[c], y) - z[c]|; the vector lanes compute plane.at as it
// does: (z + gx (x - plane.x)) + gy (y - plane.y).
inline double rowMaxPlaneDeviation(const double* xs, const float* z, int c0, int c1, const TrianglePlane& plane,
                                   double y) {
  double worst = 0;
  int c = c0;
#if defined(__SSE2__)
  if (c1 > c0) {
    const raster_detail::TwoLanePlane p2(plane, y);
    const __m128d mask = raster_detail::absMask();
    __m128d m = _mm_setzero_pd();
    auto pair = [&](int k) {
      const __m128d d = _mm_sub_pd(p2.at(_mm_loadu_pd(xs + k)), raster_detail::twoHeights(z + k));
      m = _mm_max_pd(_mm_and_pd(d, mask), m);
    };
    for (; c < c1; c += 2) pair(c);
    pair(c1 - 1);  // as in rowMaxDeviation
    return raster_detail::largerLane(m);
  }
#endif
  for (; c <= c1; ++c) {
    const double d = std::fabs(plane.at(xs[c], y) - double(z[c]));
    worst = d > worst ? d : worst;
  }
  return worst;
}

// best[c] = min(best[c], |plane.at(xs[c], y) - z[c]|) over c = c0..c1, NaN
// heights leaving best[c] as it is (the per-pixel error of
// measureVerticalError, the smallest over the triangles covering a pixel).
inline void rowMinPlaneDeviation(const double* xs, const float* z, int c0, int c1, const TrianglePlane& plane,
                                 double y, double* best) {
  int c = c0;
#if defined(__SSE2__)
  if (c1 - c0 >= 3) {
    const raster_detail::TwoLanePlane p2(plane, y);
    const __m128d mask = raster_detail::absMask();
    for (; c < c1; c += 2) {
      const __m128d d = _mm_and_pd(_mm_sub_pd(p2.at(_mm_loadu_pd(xs + c)), raster_detail::twoHeights(z + c)), mask);
      _mm_storeu_pd(best + c, _mm_min_pd(d, _mm_loadu_pd(best + c)));  // (d < best ? d : best; a NaN d keeps best)
    }
  }
#endif
  for (; c <= c1; ++c) {
    if (std::isnan(z[c])) continue;
    const double d = std::fabs(plane.at(xs[c], y) - double(z[c]));
    best[c] = std::min(best[c], d);
  }
}

// The plane through (a, b, c); where the triangle is degenerate seen from
// above, the horizontal plane through a.
inline TrianglePlane planeOf(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double d = orient2d(a, b, c);
  TrianglePlane p{a.x, a.y, a.z, 0, 0};
  if (d == 0) return p;
  const double bx = b.x - a.x, by = b.y - a.y, bz = b.z - a.z;
  const double cx = c.x - a.x, cy = c.y - a.y, cz = c.z - a.z;
  p.gx = (bz * cy - cz * by) / d;
  p.gy = (cz * bx - bz * cx) / d;
  return p;
}

// Index searches on a window's centres, started from the regular spacing's
// guess and corrected by walking (exact for any increasing xs / decreasing
// ys, whatever the guess; one step at most where the last block is clipped).
// The guess is the truncated index (the floor of a positive one), which
// costs one conversion instead of an inlined ceil or floor; the walk then
// takes at most one step more.
inline int firstColumnAtLeast(const HeightGrid& g, const GridFrame& f, double x) {  // first col with xs[col] >= x
  const int w = g.width;
  const double u = (x - f.x0) * f.invDx;
  int c = u > 0 ? (u < w ? int(u) : w) : 0;
  while (c > 0 && g.xs[c - 1] >= x) --c;
  while (c < w && g.xs[c] < x) ++c;
  return c;
}
inline int lastColumnAtMost(const HeightGrid& g, const GridFrame& f, double x) {  // last col with xs[col] <= x
  const int w = g.width;
  const double u = (x - f.x0) * f.invDx;
  int c = u >= 0 ? (u < w - 1 ? int(u) : w - 1) : -1;
  while (c < w - 1 && g.xs[c + 1] <= x) ++c;
  while (c >= 0 && g.xs[c] > x) --c;
  return c;
}
inline int firstRowAtMost(const HeightGrid& g, const GridFrame& f, double y) {  // first row with ys[row] <= y
  const int h = g.height;
  const double u = (f.y0 - y) * f.invDy;
  int r = u > 0 ? (u < h ? int(u) : h) : 0;
  while (r > 0 && g.ys[r - 1] <= y) --r;
  while (r < h && g.ys[r] > y) ++r;
  return r;
}
inline int lastRowAtLeast(const HeightGrid& g, const GridFrame& f, double y) {  // last row with ys[row] >= y
  const int h = g.height;
  const double u = (f.y0 - y) * f.invDy;
  int r = u >= 0 ? (u < h - 1 ? int(u) : h - 1) : -1;
  while (r < h - 1 && g.ys[r + 1] >= y) ++r;
  while (r >= 0 && g.ys[r] < y) --r;
  return r;
}

// Calls visitRow(row, colLo, colHi) for every row of pixel centres of the
// grid inside the closed triangle (a, b, c), counter-clockwise seen from
// above, with the columns colLo..colHi (non-empty) of that row inside it; a
// tolerance of 1e-6 pixel makes sure that centres on an edge are never
// missed (a centre on a shared edge is visited for both triangles).
// visitRow returns false to stop early; the function then returns false,
// else true.
template <class VisitRow>
bool forEachPixelRowInTriangle(const HeightGrid& g, const GridFrame& f, const Vec3& a, const Vec3& b, const Vec3& c,
                               VisitRow&& visitRow) {
  const double ymin = std::min({a.y, b.y, c.y}), ymax = std::max({a.y, b.y, c.y});
  const double slack = 1e-6;
  const double tolY = slack * f.dy;
  const int rowLo = firstRowAtMost(g, f, ymax + tolY);
  const int rowHi = lastRowAtLeast(g, f, ymin - tolY);
  if (rowLo > rowHi) return true;
  const Vec3* v[3] = {&a, &b, &c};
  const double tol = slack * f.dx;
  // Per sloped edge: x on the edge at height y is p.x + (ex / ey) (y - p.y);
  // edges going up (ey > 0) bound the span from the east, going down from
  // the west; a horizontal edge only empties rows on its outer side.
  struct Edge {
    double px, py, slope;
  } east[3], west[3];
  int nEast = 0, nWest = 0;
  struct Flat {
    double py, ex;
  } flat[3];
  int nFlat = 0;
  for (int e = 0; e < 3; ++e) {
    const Vec3& p = *v[e];
    const Vec3& q = *v[(e + 1) % 3];
    const double ex = q.x - p.x, ey = q.y - p.y;
    if (ey == 0) flat[nFlat++] = {p.y, ex};
    else if (ey > 0) east[nEast++] = {p.x, p.y, ex / ey};
    else west[nWest++] = {p.x, p.y, ex / ey};
  }
  for (int row = rowLo; row <= rowHi; ++row) {
    const double y = g.ys[row];
    double lo = -INFINITY, hi = INFINITY;
    bool empty = false;
    // Inside the counter-clockwise edge p->q: ex (y - py) - ey (x - px) >= 0.
    for (int k = 0; k < nFlat; ++k) empty |= flat[k].ex * (y - flat[k].py) < -tol * std::fabs(flat[k].ex);
    for (int k = 0; k < nEast; ++k) hi = std::min(hi, east[k].px + east[k].slope * (y - east[k].py) + tol);
    for (int k = 0; k < nWest; ++k) lo = std::max(lo, west[k].px + west[k].slope * (y - west[k].py) - tol);
    if (empty || lo > hi) continue;
    const int colLo = firstColumnAtLeast(g, f, lo);
    const int colHi = lastColumnAtMost(g, f, hi);
    if (colLo > colHi) continue;
    if (!visitRow(row, colLo, colHi)) return false;
  }
  return true;
}

// Calls visit(col, row) for every pixel centre of forEachPixelRowInTriangle.
template <class Visit>
bool forEachPixelInTriangle(const HeightGrid& g, const GridFrame& f, const Vec3& a, const Vec3& b, const Vec3& c,
                            Visit&& visit) {
  return forEachPixelRowInTriangle(g, f, a, b, c, [&](int row, int colLo, int colHi) {
    for (int col = colLo; col <= colHi; ++col)
      if (!visit(col, row)) return false;
    return true;
  });
}

}  // namespace landmesh
