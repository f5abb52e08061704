#include "landmesh/lod/lod_parent.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "../simplify/simplify_test_support.hpp"
#include "landmesh/core/raster_frame.hpp"
#include "landmesh/grid/grid_mesh.hpp"

namespace landmesh {
namespace {

// A small raster of W x H one-metre pixels, tiles of `cs` pixels at level 0.
// A child's mesh is a lattice on its core's pixel edges (so neighbours share
// their seam points bit for bit, as stitched leaves do), heights f(x, y);
// its heights grid holds f at the pixel centres.
struct Raster {
  int64_t W, H, cs;
  double (*f)(double, double);

  RasterFrame frame(int level) const { return RasterFrame{W, H, int64_t{1} << level, 1.0, 1.0}; }
  PixelRect core(int level, TileKey k) const {
    const int64_t ws = (W + (int64_t{1} << level) - 1) >> level, hs = (H + (int64_t{1} << level) - 1) >> level;
    return {k.col * cs, k.row * cs, std::min((k.col + 1) * cs, ws), std::min((k.row + 1) * cs, hs)};
  }
  Rect ground(int level, TileKey k) const {
    const RasterFrame fr = frame(level);
    const PixelRect c = core(level, k);
    return {fr.edgeX(c.x0), fr.edgeY(c.y1), fr.edgeX(c.x1), fr.edgeY(c.y0)};
  }
  LodPiece leaf(TileKey k) const {
    const PixelRect c = core(0, k);
    HeightGrid lattice;
    lattice.width = static_cast<int>(c.width() + 1);
    lattice.height = static_cast<int>(c.height() + 1);
    for (int64_t i = c.x0; i <= c.x1; ++i) lattice.xs.push_back(static_cast<double>(i));
    for (int64_t j = c.y0; j <= c.y1; ++j) lattice.ys.push_back(static_cast<double>(H - j));
    for (double y : lattice.ys)
      for (double x : lattice.xs) lattice.z.push_back(static_cast<float>(f(x, y)));
    HeightGrid centres;
    centres.width = static_cast<int>(c.width());
    centres.height = static_cast<int>(c.height());
    for (int64_t j = c.y0; j < c.y1; ++j)
      for (int64_t i = c.x0; i < c.x1; ++i) centres.z.push_back(static_cast<float>(f(i + 0.5, H - j - 0.5)));
    for (int64_t i = c.x0; i < c.x1; ++i) centres.xs.push_back(i + 0.5);
    for (int64_t j = c.y0; j < c.y1; ++j) centres.ys.push_back(H - j - 0.5);
    std::vector<uint8_t> rgb(static_cast<std::size_t>(c.width() * c.height() * 3), static_cast<uint8_t>(k.col * 50));
    return makeLodPiece(k, buildGridMesh(lattice), centres, c.x0, c.y0, c, ground(0, k), rgb.data(),
                        static_cast<int>(c.width()), static_cast<int>(c.height()));
  }
  LodParentSpec spec(int level, TileKey k, double maxError) const {
    LodParentSpec s;
    s.core = core(level, k);
    s.coreGround = ground(level, k);
    s.west = k.col > 0;
    s.east = (k.col + 1) * cs * (int64_t{1} << level) < W;
    s.north = k.row > 0;
    s.south = (k.row + 1) * cs * (int64_t{1} << level) < H;
    s.maxError = maxError;
    s.textureW = static_cast<int>(s.core.width());
    s.textureH = static_cast<int>(s.core.height());
    return s;
  }
};

std::vector<std::pair<double, double>> pointsOn(const TileMesh& m, const SeamLine& line) {
  std::vector<std::pair<double, double>> out;
  for (const Vec3& p : m.positions)
    if (line.contains(p)) out.emplace_back(line.along(p), p.z);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(LodPiece, SamplesEverySecondPixelOfTheCore) {
  HeightGrid g = test::makeGrid(5, 3, 1.0, [](int i, int j) { return i == 1 && j == 1 ? NAN : float(i + 10 * j); });
  // The grid's column 0 is sampled column 3, row 0 is row 2; the core is columns 3..7, rows 2..4.
  const LodPiece p = makeLodPiece({0, 0}, TileMesh{}, g, 3, 2, {3, 2, 8, 5}, {}, nullptr, 0, 0);
  // Parent column i samples column 2i: columns 4 and 6 (grid 1, 3); rows 2 and 4 (grid 0, 2).
  EXPECT_EQ(p.px0, 2);
  EXPECT_EQ(p.py0, 1);
  ASSERT_EQ(p.pw, 2);
  ASSERT_EQ(p.ph, 2);
  EXPECT_EQ(p.z[0], 1.0f);
  EXPECT_EQ(p.z[1], 3.0f);
  EXPECT_EQ(p.z[2], 21.0f);
  EXPECT_EQ(p.z[3], 23.0f);
  EXPECT_EQ(p.xs, (std::vector<double>{g.xs[1], g.xs[3]}));
  EXPECT_EQ(p.ys, (std::vector<double>{g.ys[0], g.ys[2]}));
  const LodPiece q = makeLodPiece({0, 0}, TileMesh{}, g, 3, 2, {3, 3, 8, 5}, {}, nullptr, 0, 0);
  ASSERT_EQ(q.ph, 1);  // row 4 only
  EXPECT_TRUE(std::isnan(makeLodPiece({0, 0}, TileMesh{}, g, 3, 3, {3, 3, 8, 5}, {}, nullptr, 0, 0).z[0]));
  EXPECT_TRUE(p.rgb.empty());
}

TEST(LodPiece, HalvesOddImages) {
  const std::vector<uint8_t> rgb = {0, 0, 0, 10, 10, 10, 20, 20, 20,  //
                                    30, 30, 30, 40, 40, 40, 50, 50, 50};
  int w = 0, h = 0;
  const std::vector<uint8_t> half = halveImage(rgb.data(), 3, 2, &w, &h);
  ASSERT_EQ(w, 2);
  ASSERT_EQ(h, 1);
  EXPECT_EQ(half[0], 20);  // (0 + 10 + 30 + 40) / 4
  EXPECT_EQ(half[3], 35);  // (20 + 50) / 2
}

TEST(LodParent, WeldsSharedSeamPoints) {
  const Raster r{16, 8, 8, [](double x, double y) { return 0.1 * x + 0.2 * y; }};
  const LodPiece a = r.leaf({0, 0}), b = r.leaf({0, 1});
  const TileMesh m = weldMeshes({&a.mesh, &b.mesh});
  EXPECT_EQ(m.positions.size(), a.mesh.positions.size() + b.mesh.positions.size() - 9);
  EXPECT_EQ(m.triangles.size(), a.mesh.triangles.size() + b.mesh.triangles.size());
}

TEST(LodParent, APlaneBecomesTwoTriangles) {
  const Raster r{16, 16, 8, [](double x, double y) { return 3 + 0.1 * x - 0.05 * y; }};
  std::vector<LodPiece> kids;
  for (int64_t row = 0; row < 2; ++row)
    for (int64_t col = 0; col < 2; ++col) kids.push_back(r.leaf({row, col}));
  const LodParent p = buildLodParent({&kids[3], &kids[1], &kids[0], &kids[2]}, r.spec(1, {0, 0}, 0.01));
  EXPECT_EQ(p.mesh.triangles.size(), 2u);
  EXPECT_EQ(p.trianglesMerged, 4 * 2 * 64);
  EXPECT_LE(p.error.max, 1e-6);
  EXPECT_EQ(p.error.samples, 64);
  EXPECT_NEAR(test::projectedArea(p.mesh), 256.0, 1e-9);
  ASSERT_EQ(p.rgb.size(), 8u * 8 * 3);
  EXPECT_EQ(p.rgb[0], 0);           // north-west texel: child column 0
  EXPECT_EQ(p.rgb[7 * 3], 50);      // north-east texel: child column 1
}

// Two parents side by side, each from its own four children: the line they
// share keeps the same points on both, the bound holds, nothing flips, and
// the children's order of arrival does not matter.
TEST(LodParent, NeighbourParentsShareTheirSideAndHoldTheBound) {
  const Raster r{32, 16, 8, [](double x, double y) {
                   double z = 40 + 2 * std::sin(0.3 * x) + std::cos(0.2 * y);
                   if (x > 10 && x < 22 && y > 4 && y < 12) z += 8;  // a building across the seam
                   return z;
                 }};
  std::vector<LodPiece> kids;
  for (int64_t row = 0; row < 2; ++row)
    for (int64_t col = 0; col < 4; ++col) kids.push_back(r.leaf({row, col}));
  const double bound = 0.4;
  const LodParent west = buildLodParent({&kids[0], &kids[1], &kids[4], &kids[5]}, r.spec(1, {0, 0}, bound));
  const LodParent east = buildLodParent({&kids[2], &kids[3], &kids[6], &kids[7]}, r.spec(1, {0, 1}, bound));
  const LodParent eastAgain = buildLodParent({&kids[7], &kids[6], &kids[3], &kids[2]}, r.spec(1, {0, 1}, bound));
  EXPECT_EQ(east.mesh, eastAgain.mesh);
  const SeamLine shared{true, 16.0};
  const auto pw = pointsOn(west.mesh, shared), pe = pointsOn(east.mesh, shared);
  EXPECT_EQ(pw, pe);
  EXPECT_GE(pw.size(), 2u);
  EXPECT_LT(pw.size(), 17u);
  for (const LodParent* p : {&west, &east}) {
    EXPECT_EQ(p->border.unremovable, 0);
    EXPECT_LE(p->error.max, bound + 1e-9);
    EXPECT_NEAR(test::projectedArea(p->mesh), 256.0, 1e-6);
    EXPECT_LT(p->mesh.triangles.size(), static_cast<std::size_t>(p->trianglesMerged) / 2);
    for (const Tri& t : p->mesh.triangles)
      EXPECT_GT(orient2d(p->mesh.positions[t.v[0]], p->mesh.positions[t.v[1]], p->mesh.positions[t.v[2]]), 0.0);
  }
}

}  // namespace
}  // namespace landmesh
