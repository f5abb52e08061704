// OGC 3D Tiles 1.1 tileset.json: a quadtree of levels of detail whose
// leaves are the run's tiles (DIR/tiles/R_C.glb) and whose parents each
// cover 2 x 2 children (DIR/tiles/lodL/R_C.glb), up to one root.
//
// Frames: every tile has its own east-north-up frame (geo/local_frame.hpp),
// in which its glb content is written (y-up, as 3D Tiles turns glTF z-up)
// and its bounding box is given. The root's `transform` takes its frame to
// earth-centred, earth-fixed WGS 84 (EPSG:4978); every other tile's takes
// its frame to its parent's, so that the product of the transforms from the
// root down is the tile's own frame. A tile's box holds its own content and
// every child's box, so that culling a tile culls nothing visible below it.
#pragma once

#include <string>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/geo/local_frame.hpp"

namespace landmesh {

struct TilesetNode {
  std::string uri;             // content, relative to tileset.json ("" = none)
  LocalFrame frame;            // the tile's frame (ECEF)
  bool hasContentBox = false;  // whether lo/hi hold the content's extent
  Vec3 lo, hi;                 // the content's extent in `frame` (metres)
  // How far a position read back from the content may lie from the exact
  // one, per axis (float32 or quantization rounding), metres; the box grows
  // by it.
  double positionError = 0;
  double geometricError = 0;   // metres
  std::vector<int> children;   // indices into the node list
};

// Slack added to every box on top of the content's position error
// (metres): viewers test containment in float32.
inline constexpr double kTilesetBoxSlack = 0.01;

// The tileset JSON text, rooted at nodes[root]. A node with neither
// content nor children gets a box of zero size (the slack) at its origin.
std::string formatTileset(const std::vector<TilesetNode>& nodes, int root);

}  // namespace landmesh
