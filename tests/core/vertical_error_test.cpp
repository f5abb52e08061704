#include "landmesh/core/vertical_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "landmesh/grid/grid_mesh.hpp"
#include "simplify/simplify_test_support.hpp"

namespace landmesh {
namespace {

using test::makeGrid;
using test::windowRect;

TEST(VerticalError, IsExact) {
  const HeightGrid g = makeGrid(5, 5, 1.0, [](int i, int j) { return i == 2 && j == 2 ? 2.0f : 0.0f; });
  const TileMesh in = buildGridMesh(g);
  const VerticalError self = measureVerticalError(in, g, windowRect(g));
  EXPECT_EQ(self.samples, 25);
  EXPECT_EQ(self.max, 0.0);
  // Two triangles on the four corners: every sample is at 0 but the centre (2 m).
  TileMesh two;
  two.positions = {{0.5, 0.5, 0}, {4.5, 0.5, 0}, {4.5, 4.5, 0}, {0.5, 4.5, 0}};
  two.triangles = {{{0, 1, 2}}, {{0, 2, 3}}};
  const VerticalError e = measureVerticalError(two, g, windowRect(g));
  EXPECT_EQ(e.samples, 25);
  EXPECT_DOUBLE_EQ(e.max, 2.0);
  EXPECT_NEAR(e.rmse, std::sqrt(4.0 / 25.0), 1e-12);
  // Region half-open: [xmin, xmax) x (ymin, ymax]: columns 0..1, rows with y in (2, 5].
  const VerticalError part = measureVerticalError(two, g, {0.0, 2.0, 2.0, 5.0});
  EXPECT_EQ(part.samples, 6);  // 2 columns x 3 rows
}

}  // namespace
}  // namespace landmesh
