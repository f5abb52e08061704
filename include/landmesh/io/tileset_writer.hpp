// OGC 3D Tiles 1.1 tileset.json: a quadtree of levels of detail whose
// leaves are the run's tiles (DIR/tiles/R_C.glb) and whose parents each
// cover 2 x 2 children (DIR/tiles/lodL/R_C.glb), up to one root.
//
// Frame: every bounding volume is a box in the raster frame (x = E - x0,
// y = N - y0, z = height, metres; the glb content is y-up and 3D Tiles turns
// it z-up, which gives exactly this frame). The root's transform takes the
// raster frame to earth-centred, earth-fixed coordinates (see
// localToEcefTransform in tiling/raster_source.hpp).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "landmesh/core/mesh.hpp"

namespace landmesh {

struct TilesetNode {
  std::string uri;        // content, relative to tileset.json ("" = none)
  Rect ground;            // raster frame metres
  double zmin = 0, zmax = 0;
  double geometricError = 0;  // metres
  std::vector<int> children;  // indices into the node list
};

// The tileset JSON text. `transform` is column-major (3D Tiles order).
std::string formatTileset(const std::vector<TilesetNode>& nodes, int root, const std::array<double, 16>& transform);

}  // namespace landmesh
