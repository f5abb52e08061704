#include "landmesh/simplify/collapse_cost.hpp"

#include <gtest/gtest.h>

#include "landmesh/grid/grid_mesh.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::makeGrid;

TEST(CollapseCost, ZeroOnTheSurfacesPlanesAndPositiveOffThem) {
  const HeightGrid g = makeGrid(6, 6, 1.0, [](int i, int j) { return float(0.5 * i + 0.25 * j + 100); });
  const TileMesh m = buildGridMesh(g);
  const CollapseCost cost(m, {0, 0, 100}, false, 1.0);
  const CollapseCost::Edge e = cost.edge(14, 15);
  EXPECT_NEAR(cost.at(e, m.positions[14]), 0, 1e-9);
  EXPECT_NEAR(cost.at(e, m.positions[15]), 0, 1e-9);
  const Vec3 off{m.positions[14].x, m.positions[14].y, m.positions[14].z + 1};
  EXPECT_GT(cost.at(e, off), 0.1);
  Vec3 optimum;
  EXPECT_FALSE(cost.optimum(e, &optimum)) << "a single plane has no unique minimiser";
}

TEST(CollapseCost, TheOptimumOfACornerIsTheCorner) {
  // A roof ridge meeting a gable: three planes through (3, 3, 3).
  const HeightGrid g = makeGrid(7, 7, 1.0, [](int i, int j) { return float(3 - std::abs(i - 3) - 0.5 * std::abs(j - 3)); });
  const TileMesh m = buildGridMesh(g);
  const CollapseCost cost(m, {0, 0, 0}, false, 1.0);
  const uint32_t centre = uint32_t(g.index(3, 3)), next = uint32_t(g.index(4, 3));
  Vec3 optimum;
  ASSERT_TRUE(cost.optimum(cost.edge(centre, next), &optimum));
  EXPECT_NEAR(optimum.x, m.positions[centre].x, 1e-6);
  EXPECT_NEAR(optimum.y, m.positions[centre].y, 1e-6);
  EXPECT_NEAR(optimum.z, m.positions[centre].z, 1e-6);
}

TEST(CollapseCost, ColourTermWeighsTheColourChangeAndMergesToTheMean) {
  HeightGrid g = makeGrid(4, 4, 1.0, [](int, int) { return 0.0f; });
  g.colors.assign(g.z.size(), Rgb{0.5f, 0.5f, 0.5f});
  g.colors[g.index(2, 1)] = {1.0f, 0.0f, 0.0f};
  const TileMesh m = buildGridMesh(g);
  const uint32_t grey = uint32_t(g.index(1, 1)), red = uint32_t(g.index(2, 1)), grey2 = uint32_t(g.index(1, 2));
  const CollapseCost light(m, {0, 0, 0}, true, 1.0), heavy(m, {0, 0, 0}, true, 2.0), none(m, {0, 0, 0}, false, 1.0);
  EXPECT_NEAR(light.at(light.edge(grey, grey2), m.positions[grey]), 0, 1e-12);
  const double c1 = light.at(light.edge(grey, red), m.positions[grey]);
  EXPECT_GT(c1, 0.01);
  EXPECT_NEAR(heavy.at(heavy.edge(grey, red), m.positions[grey]), 4 * c1, 1e-12) << "colorWeight squared";
  EXPECT_NEAR(none.at(none.edge(grey, red), m.positions[grey]), 0, 1e-12);
  CollapseCost merged = light;
  merged.merge(grey, red);
  const Rgb mean = merged.color(grey, {});
  EXPECT_GT(mean.r, 0.5f);
  EXPECT_LT(mean.g, 0.5f);
  EXPECT_EQ(none.color(grey, Rgb{0.1f, 0.2f, 0.3f}), (Rgb{0.1f, 0.2f, 0.3f})) << "without colour: the fallback";
}

}  // namespace
}  // namespace landmesh
