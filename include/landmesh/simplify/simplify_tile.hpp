// Step 3 of the method: simplification of one tile window's grid mesh with
// the improved quadric error metric of Liu et al. (Garland & Heckbert 1997
// edge collapse; colour in the metric as Garland & Heckbert 1998 / Hoppe
// 1999; segmentation into planar regions handled by a bucket queue with a
// cheap error, complex objects by the exact heap).
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

struct SimplifyOptions {
  // Upper bound (metres) on the vertical distance between the simplified
  // surface and the height of every valid sampled pixel centre of the window
  // that the grid mesh covers. Used when ratio == 0.
  double maxError = 0.5;
  // When > 0: stop when the triangle count reaches ratio * input triangles
  // (maxError is then not a bound).
  double ratio = 0.0;
  // Weight of the colour term (colour in [0,1] per channel) against the
  // geometric term (metres); 0 disables colour. Ignored when the mesh has
  // no colours.
  double colorWeight = 1.0;
};

struct SimplifyStats {
  int64_t trianglesIn = 0;
  int64_t trianglesOut = 0;
};

// Simplifies the grid mesh `gridMesh` (as built by buildGridMesh(grid)) of
// the window `grid`. Guarantees: no triangle of the result flips or becomes
// degenerate seen from above; vertices on the window's border lines
// (x == grid.xs.front()/back(), y == grid.ys.front()/back()) stay on the
// same line(s) (corners stay put); nodata holes stay holes. Deterministic:
// the same input gives the same output bytes on any thread. Never throws
// except on allocation failure.
TileMesh simplifyTile(const HeightGrid& grid, TileMesh gridMesh, const SimplifyOptions& options,
                      SimplifyStats* stats = nullptr);

struct VerticalError {
  double rmse = 0;      // metres
  double max = 0;       // metres
  int64_t samples = 0;  // valid pixel centres inside `region` covered by the mesh
};

// Measures the vertical error of `mesh` against the valid sampled pixel
// centres of `grid` that lie inside `region` (half-open [xmin,xmax) x
// (ymin,ymax], metres) and are covered by a triangle. Exact: every sample
// is interpolated on its triangle.
VerticalError measureVerticalError(const TileMesh& mesh, const HeightGrid& grid, const Rect& region);

}  // namespace landmesh
