// After stitching: restores the vertical error bound near the seams.
//
// Stitching moves the moved side's seam vertices onto the reference side's
// seam polyline (and pins seam ends to the grid's height), which tilts the
// moved side's triangles that touch the seam: a large ground triangle whose
// seam vertex took a roof edge's height lifts the ground. This step finds
// every triangle whose surface is more than maxError from a valid sampled
// pixel centre it covers and inserts that worst pixel centre (with its grid
// height) as a new vertex, splitting the triangle (or the edge the centre
// lies on), until no triangle violates the bound. Seam vertices never move
// and no point is inserted on a cut line (pixel centres never lie on one),
// so the seams stay bit-identical between neighbours and the result depends
// only on this tile: any finish order gives the same bytes.
//
// Frame: the raster frame (metres). Kernel: no exceptions, no I/O.
#pragma once

#include <cstdint>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

struct RefineStats {
  int64_t inserted = 0;    // vertices added
  int64_t unfixable = 0;   // violations at an existing vertex (its height is kept)
};

// Inserts grid pixel centres into `mesh` until every valid pixel centre of
// `grid` inside `region` that a triangle covers is within maxError (metres)
// of that triangle's surface. Triangles stay counter-clockwise and
// non-degenerate seen from above (points within 1e-6 m of an edge are put on
// it; points within 1e-6 m of a vertex are not inserted).
// With onlyAtRegionLines, only the triangles with a corner within 1e-3
// pixel of one of the region's four lines (x = xmin, xmax; y = ymin, ymax)
// are checked, and those their refinement makes: the pipeline's tiles,
// where the cut and the stitching changed only those, and the others are
// the simplifier's, already within the bound.
RefineStats refineToMaxError(TileMesh& mesh, const HeightGrid& grid, const Rect& region, double maxError,
                             bool onlyAtRegionLines = false);

}  // namespace landmesh
