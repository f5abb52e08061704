// The vertical error of a mesh against the pixels of a window: what every
// step that promises a bound (simplification, the seam refinement, the 3D
// Tiles parents) and the run report measure.
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

struct VerticalError {
  double rmse = 0;      // metres
  double max = 0;       // metres
  int64_t samples = 0;  // valid pixel centres inside `region` covered by the mesh
};

// Measures the vertical error of `mesh` against the valid sampled pixel
// centres of `grid` that lie inside `region` (half-open [xmin,xmax) x
// (ymin,ymax], metres) and are covered by a triangle. Exact: every sample
// is interpolated on its triangle (core/triangle_raster.hpp); a sample on
// the closed footprint of several triangles takes the smallest of their
// errors. Triangles that are flipped or flat seen from above cover nothing.
VerticalError measureVerticalError(const TileMesh& mesh, const HeightGrid& grid, const Rect& region);

}  // namespace landmesh
