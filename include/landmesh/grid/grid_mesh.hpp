// Step 2 of the method: the regular grid mesh of one tile window.
#pragma once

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

}  // namespace landmesh
