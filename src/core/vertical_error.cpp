#include "landmesh/core/vertical_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "landmesh/core/triangle_raster.hpp"

namespace landmesh {

VerticalError measureVerticalError(const TileMesh& mesh, const HeightGrid& grid, const Rect& region) {
  VerticalError err;
  if (grid.width < 1 || grid.height < 1) return err;
  const GridFrame frame = GridFrame::of(grid);
  // Each sample's error is the smallest over the triangles whose closed
  // projection (with the rasteriser's 1e-6 pixel slack) contains it: on a
  // shared edge they agree, and a sliver reached only through the slack is
  // not extrapolated past its edge.
  std::vector<double> best(grid.z.size(), std::numeric_limits<double>::infinity());
  // The region's columns (x in [xmin, xmax)) and rows (y in (ymin, ymax]).
  int cols[2] = {0, grid.width - 1}, rows[2] = {0, grid.height - 1};
  while (cols[0] < grid.width && !(grid.xs[cols[0]] >= region.xmin)) ++cols[0];
  while (cols[1] >= 0 && !(grid.xs[cols[1]] < region.xmax)) --cols[1];
  while (rows[0] < grid.height && !(grid.ys[rows[0]] <= region.ymax)) ++rows[0];
  while (rows[1] >= 0 && !(grid.ys[rows[1]] > region.ymin)) --rows[1];
  for (const Tri& t : mesh.triangles) {
    const Vec3& a = mesh.positions[t.v[0]];
    const Vec3& b = mesh.positions[t.v[1]];
    const Vec3& c = mesh.positions[t.v[2]];
    if (!(orient2d(a, b, c) > 0)) continue;  // a flipped or flat triangle covers nothing
    const TrianglePlane plane = planeOf(a, b, c);
    forEachPixelRowInTriangle(grid, frame, a, b, c, [&](int row, int colLo, int colHi) {
      if (row < rows[0] || row > rows[1]) return true;
      const double y = grid.ys[row];
      const float* zr = grid.z.data() + grid.index(0, row);
      double* br = best.data() + grid.index(0, row);
      rowMinPlaneDeviation(grid.xs.data(), zr, std::max(colLo, cols[0]), std::min(colHi, cols[1]), plane, y, br);
      return true;
    });
  }
  double sum2 = 0;
  for (double d : best) {
    if (!std::isfinite(d)) continue;
    sum2 += d * d;
    err.max = std::max(err.max, d);
    ++err.samples;
  }
  err.rmse = err.samples > 0 ? std::sqrt(sum2 / static_cast<double>(err.samples)) : 0;
  return err;
}

}  // namespace landmesh
