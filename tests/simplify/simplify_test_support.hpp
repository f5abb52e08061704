// Helpers for the simplifier's tests: grids made in memory, the real DSMs of
// ../shared/data read through GDAL, and the invariant checks.
#pragma once

#include <gdal.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <random>
#include <map>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/synth/town_generator.hpp"

namespace landmesh::test {

// A w x h window with pixel size `pixel` metres, column 0 centred at
// x = pixel/2, row 0 (north) at y = (h - 1/2) pixel, heights z(col, row).
inline HeightGrid makeGrid(int w, int h, double pixel, const std::function<float(int, int)>& z) {
  HeightGrid g;
  g.width = w;
  g.height = h;
  g.z.resize(static_cast<std::size_t>(w) * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) g.z[g.index(i, j)] = z(i, j);
  for (int i = 0; i < w; ++i) g.xs.push_back((i + 0.5) * pixel);
  for (int j = 0; j < h; ++j) g.ys.push_back((h - j - 0.5) * pixel);
  return g;
}

// A w x w window of the synthetic town (0.2 m; the town's columns and rows
// w .. 2w - 1), optionally with nodata holes.
inline HeightGrid townWindow(int w, double holeFraction) {
  TownOptions t;
  t.width = t.height = 4 * w;
  t.holeFraction = holeFraction;
  std::vector<float> z(std::size_t(w) * w);
  renderTownHeights(t, w, w, w, w, z.data());
  return makeGrid(w, w, 0.2, [&](int i, int j) {
    const float v = z[std::size_t(j) * w + i];
    return v == kTownNodata ? NAN : v;
  });
}

// Reads a whole single-band DSM (nodata -> NaN) and, when orthoPath is not
// empty, its RGB orthophoto on the same grid as colours in [0, 1].
inline bool readDsm(const std::string& dsmPath, const std::string& orthoPath, HeightGrid* g) {
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen(dsmPath.c_str(), GA_ReadOnly);
  if (!ds) return false;
  const int w = GDALGetRasterXSize(ds), h = GDALGetRasterYSize(ds);
  double gt[6] = {0, 1, 0, 0, 0, -1};
  GDALGetGeoTransform(ds, gt);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  int hasNodata = 0;
  const double nodata = GDALGetRasterNoDataValue(band, &hasNodata);
  g->width = w;
  g->height = h;
  g->z.resize(static_cast<std::size_t>(w) * h);
  const CPLErr err = GDALRasterIO(band, GF_Read, 0, 0, w, h, g->z.data(), w, h, GDT_Float32, 0, 0);
  GDALClose(ds);
  if (err != CE_None) return false;
  for (float& v : g->z)
    if ((hasNodata && v == static_cast<float>(nodata)) || !std::isfinite(v)) v = NAN;
  g->xs.clear();
  g->ys.clear();
  for (int i = 0; i < w; ++i) g->xs.push_back((i + 0.5) * gt[1]);
  for (int j = 0; j < h; ++j) g->ys.push_back((h - j - 0.5) * -gt[5]);
  if (orthoPath.empty()) return true;
  GDALDatasetH o = GDALOpen(orthoPath.c_str(), GA_ReadOnly);
  if (!o || GDALGetRasterXSize(o) != w || GDALGetRasterYSize(o) != h || GDALGetRasterCount(o) < 3) {
    if (o) GDALClose(o);
    return false;
  }
  std::vector<uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  int bands[3] = {1, 2, 3};
  const CPLErr e2 = GDALDatasetRasterIO(o, GF_Read, 0, 0, w, h, rgb.data(), w, h, GDT_Byte, 3, bands, 3,
                                        3 * w, 1);
  GDALClose(o);
  if (e2 != CE_None) return false;
  g->colors.resize(static_cast<std::size_t>(w) * h);
  for (std::size_t k = 0; k < g->colors.size(); ++k)
    g->colors[k] = {rgb[3 * k] / 255.0f, rgb[3 * k + 1] / 255.0f, rgb[3 * k + 2] / 255.0f};
  return true;
}

inline Rect windowRect(const HeightGrid& g) {
  return {g.xs.front() - 1, g.ys.back() - 1, g.xs.back() + 1, g.ys.front() + 1};
}

// Which pixel centres the mesh covers (1) and how often (a valid height
// field without overlap covers each interior centre once; centres on edges
// are counted by every triangle touching them, so only 0 / >0 is compared).
inline std::vector<uint8_t> coverage(const TileMesh& m, const HeightGrid& g) {
  std::vector<uint8_t> cov(g.z.size(), 0);
  const GridFrame f = GridFrame::of(g);
  for (const Tri& t : m.triangles) {
    forEachPixelInTriangle(g, f, m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]],
                           [&](int c, int r) {
                             cov[g.index(c, r)] = 1;
                             return true;
                           });
  }
  return cov;
}

inline double projectedArea(const TileMesh& m) {
  double a = 0;
  for (const Tri& t : m.triangles) a += orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]);
  return a / 2;
}

// Points covered by more than one triangle seen from above, sampled on a
// lattice of `perPixel` x `perPixel` points per pixel offset from the pixel
// centres (so that sample points are not on lattice lines, where triangles
// touch): 0 for a height field without overlap.
inline int64_t overlapSamples(const TileMesh& m, const HeightGrid& g, int perPixel = 8) {
  const GridFrame f = GridFrame::of(g);
  const double sx = f.dx / perPixel, sy = f.dy / perPixel;
  const double x0 = g.xs.front() + 0.3183 * sx, y0 = g.ys.back() + 0.2718 * sy;
  const int64_t nx = int64_t(std::ceil((g.xs.back() - g.xs.front()) / sx)) + 1;
  const int64_t ny = int64_t(std::ceil((g.ys.front() - g.ys.back()) / sy)) + 1;
  std::vector<uint8_t> count(std::size_t(nx * ny), 0);
  int64_t overlaps = 0;
  for (const Tri& t : m.triangles) {
    const Vec3 &a = m.positions[t.v[0]], &b = m.positions[t.v[1]], &c = m.positions[t.v[2]];
    if (!(orient2d(a, b, c) > 0)) continue;
    const int64_t i0 = std::max<int64_t>(0, int64_t(std::floor((std::min({a.x, b.x, c.x}) - x0) / sx)));
    const int64_t i1 = std::min<int64_t>(nx - 1, int64_t(std::ceil((std::max({a.x, b.x, c.x}) - x0) / sx)));
    const int64_t j0 = std::max<int64_t>(0, int64_t(std::floor((std::min({a.y, b.y, c.y}) - y0) / sy)));
    const int64_t j1 = std::min<int64_t>(ny - 1, int64_t(std::ceil((std::max({a.y, b.y, c.y}) - y0) / sy)));
    for (int64_t j = j0; j <= j1; ++j)
      for (int64_t i = i0; i <= i1; ++i) {
        const Vec3 p{x0 + double(i) * sx, y0 + double(j) * sy, 0};
        if (orient2d(a, b, p) > 0 && orient2d(b, c, p) > 0 && orient2d(c, a, p) > 0 &&
            ++count[std::size_t(j * nx + i)] == 2)
          ++overlaps;
      }
  }
  return overlaps;
}

// The height-field and border invariants of simplifyTile: no flipped or
// zero-area triangle seen from above; nothing overlaps; the same covered
// pixel centres (so holes stay holes and no nodata centre is covered); the
// footprint the same or grown into holes (by triangles holding no pixel
// centre, see SimplifyOptions::cutHoleCorners: half a pixel each, so a
// loose bound is half a pixel per input vertex); every vertex inside the window, exactly on
// a border line when on it (to 1 micrometre), corners kept.
inline void expectTileInvariants(const TileMesh& in, const TileMesh& out, const HeightGrid& g) {
  int64_t flipped = 0;
  for (const Tri& t : out.triangles)
    flipped += !(orient2d(out.positions[t.v[0]], out.positions[t.v[1]], out.positions[t.v[2]]) > 0);
  EXPECT_EQ(flipped, 0) << "flipped or zero-area triangles seen from above";
  // No sliver thinner than 1e-4 pixel: written with 1 micrometre precision
  // (OBJ, VRML) a thinner one could become flat or flip.
  const double minHeight = 1e-4 * std::min(GridFrame::of(g).dx, GridFrame::of(g).dy);
  int64_t slivers = 0;
  for (const Tri& t : out.triangles) {
    const Vec3 &a = out.positions[t.v[0]], &b = out.positions[t.v[1]], &c = out.positions[t.v[2]];
    slivers += !hasMinHeight(a, b, c, minHeight);
  }
  EXPECT_EQ(slivers, 0) << "triangles thinner than 1e-4 pixel seen from above";
  const double ain = projectedArea(in), aout = projectedArea(out);
  EXPECT_GE(aout, ain - 1e-9 * ain) << "footprint shrank";
  EXPECT_LE(aout, ain + 0.5 * GridFrame::of(g).dx * GridFrame::of(g).dy * double(in.positions.size()))
      << "footprint grew by more than half a pixel per vertex";
  EXPECT_EQ(overlapSamples(out, g), 0) << "triangles overlap seen from above";
  EXPECT_TRUE(coverage(in, g) == coverage(out, g)) << "covered pixel centres changed (holes or borders moved)";
  const double xw = g.xs.front(), xe = g.xs.back(), yn = g.ys.front(), ys = g.ys.back();
  for (const Vec3& p : out.positions) {
    EXPECT_GE(p.x, xw);
    EXPECT_LE(p.x, xe);
    EXPECT_GE(p.y, ys);
    EXPECT_LE(p.y, yn);
    if (std::fabs(p.x - xw) < 1e-6) EXPECT_EQ(p.x, xw);
    if (std::fabs(p.x - xe) < 1e-6) EXPECT_EQ(p.x, xe);
    if (std::fabs(p.y - yn) < 1e-6) EXPECT_EQ(p.y, yn);
    if (std::fabs(p.y - ys) < 1e-6) EXPECT_EQ(p.y, ys);
  }
  if (out.colors.size() != 0) EXPECT_EQ(out.colors.size(), out.positions.size());
  for (const Tri& t : out.triangles)
    for (uint32_t v : t.v) ASSERT_LT(v, out.positions.size());
}

// Rolling ground, boxes, a rough patch (trees), noise and nodata holes.
inline HeightGrid scene(uint32_t seed, int w, int h, bool holes) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<float> noise(std::size_t(w) * h);
  for (float& n : noise) n = float((u(rng) - 0.5) * 0.05);
  std::vector<uint8_t> hole(noise.size(), 0);
  if (holes)
    for (int k = 0; k < w * h / 150; ++k) {
      const int x = int(u(rng) * (w - 1)), y = int(u(rng) * (h - 1));
      hole[y * w + x] = hole[y * w + x + 1] = hole[(y + 1) * w + x] = 1;
    }
  const int bx = int(u(rng) * w / 2), by = int(u(rng) * h / 2);
  HeightGrid g = makeGrid(w, h, 0.2, [&](int i, int j) {
    if (hole[j * w + i]) return NAN;
    double z = 50 + 1.5 * std::sin(0.04 * i) + std::cos(0.03 * j);
    if (i >= bx && i < bx + 30 && j >= by && j < by + 20) z += 6 + 0.1 * (i - bx);
    if (i > w * 3 / 4 && j > h * 3 / 4) z += 3 * u(rng);
    return float(z + noise[j * w + i]);
  });
  g.colors.resize(g.z.size());
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      g.colors[g.index(i, j)] = i < w / 2 ? Rgb{0.2f, 0.6f, 0.2f} : Rgb{0.7f, 0.7f, 0.7f};
  return g;
}

// No T-junction: every directed edge without a twin lies on the window
// border or on an edge of the grid mesh that has no twin either (a hole).
inline void expectConforming(const TileMesh& in, const TileMesh& out, const HeightGrid& g) {
  auto key = [](const Vec3& p, const Vec3& q) { return std::make_pair(std::make_pair(p.x, p.y), std::make_pair(q.x, q.y)); };
  auto openEdges = [&](const TileMesh& m) {
    std::map<std::pair<std::pair<double, double>, std::pair<double, double>>, int> e;
    for (const Tri& t : m.triangles)
      for (int k = 0; k < 3; ++k) ++e[key(m.positions[t.v[k]], m.positions[t.v[(k + 1) % 3]])];
    std::vector<std::pair<Vec3, Vec3>> open;
    for (const Tri& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = m.positions[t.v[k]];
        const Vec3& q = m.positions[t.v[(k + 1) % 3]];
        EXPECT_EQ(e[key(p, q)], 1) << "duplicate directed edge";
        if (!e.count(key(q, p))) open.push_back({p, q});
      }
    return open;
  };
  const auto inOpen = openEdges(in);
  std::map<std::pair<std::pair<double, double>, std::pair<double, double>>, int> inSet;
  for (const auto& [p, q] : inOpen) inSet[key(p, q)] = 1;
  const double xw = g.xs.front(), xe = g.xs.back(), yn = g.ys.front(), ys = g.ys.back();
  int bad = 0;
  for (const auto& [p, q] : openEdges(out)) {
    const bool border = (p.x == q.x && (p.x == xw || p.x == xe)) || (p.y == q.y && (p.y == yn || p.y == ys));
    if (!border && !inSet.count(key(p, q))) ++bad;
  }
  EXPECT_EQ(bad, 0) << "open edges inside the footprint (T-junctions or cracks)";
}

// The RMS over the covered pixel centres of the colour interpolated
// linearly between the mesh's vertex colours against the pixel's colour
// (per channel, [0, 1]): what a vertex-coloured mesh shows of the picture.
inline double colourRmse(const TileMesh& m, const HeightGrid& g) {
  const GridFrame f = GridFrame::of(g);
  double sum = 0;
  int64_t n = 0;
  for (const Tri& t : m.triangles) {
    const Vec3 &a = m.positions[t.v[0]], &b = m.positions[t.v[1]], &c = m.positions[t.v[2]];
    const double area = orient2d(a, b, c);
    if (!(area > 0)) continue;
    forEachPixelInTriangle(g, f, a, b, c, [&](int col, int row) {
      const Vec3 p{g.xs[col], g.ys[row], 0};
      const double la = orient2d(b, c, p) / area, lb = orient2d(c, a, p) / area, lc = 1 - la - lb;
      const Rgb &ca = m.colors[t.v[0]], &cb = m.colors[t.v[1]], &cc = m.colors[t.v[2]], &px = g.colors[g.index(col, row)];
      const double dr = la * ca.r + lb * cb.r + lc * cc.r - px.r, dg = la * ca.g + lb * cb.g + lc * cc.g - px.g,
                   db = la * ca.b + lb * cb.b + lc * cc.b - px.b;
      sum += (dr * dr + dg * dg + db * db) / 3;
      ++n;
      return true;
    });
  }
  return n > 0 ? std::sqrt(sum / double(n)) : 0;
}

// FNV-1a over a mesh's bytes (positions, colours, triangles): pins a result.
inline uint64_t meshHash(const TileMesh& m) {
  uint64_t h = 1469598103934665603ull;
  auto add = [&](const void* data, std::size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  };
  add(m.positions.data(), m.positions.size() * sizeof(Vec3));
  add(m.colors.data(), m.colors.size() * sizeof(Rgb));
  add(m.triangles.data(), m.triangles.size() * sizeof(Tri));
  return h;
}

}  // namespace landmesh::test
