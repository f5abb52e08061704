// Text formats of one tile: OBJ + MTL (z-up) and VRML 2.0 (y-up), plus the
// VRML root scene that inlines every tile.
//
// Coordinates (docs/contracts.md): the mesh is in the raster frame (x = E - x0,
// y = N - y0, z = height; metres). OBJ writes it as is; VRML writes
// (x, z, -y). x and y are written with 9 decimals (nanometres: the cut of
// a needle fan can put seam points micrometres apart), heights
// with 4, from the same doubles on both sides of a seam, so seam vertices
// get identical text. Faces are counter-clockwise seen from above; texture
// v points north.
#pragma once

#include <string>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/texture/texture_tile.hpp"

namespace landmesh {

struct TileText {
  std::string name;      // "R_C"
  std::string textureFile;  // "R_C.jpg", empty when untextured
  double origin[3] = {0, 0, 0};
  // glb only: the mesh is in its 3D Tiles tile's east-north-up frame
  // (geo/globe_tile.hpp), not the raster frame; asset.extras says so.
  bool tileFrame = false;
};

// OBJ text. `uv` is empty (untextured) or one per vertex.
std::string formatObj(const TileMesh& mesh, const std::vector<Uv>& uv, const TileText& tile);
// The MTL the OBJ refers to as "R_C.mtl".
std::string formatMtl(const TileText& tile);
// VRML 2.0 text of one tile (an IndexedFaceSet with ImageTexture).
std::string formatVrmlTile(const TileMesh& mesh, const std::vector<Uv>& uv, const TileText& tile);

struct SceneBounds {
  double width = 0, depth = 0;  // metres east, north
  double zmin = 0, zmax = 0;    // metres
};
// The VRML root: a Viewpoint looking at the whole area from above at an
// angle, a NavigationInfo, and an Inline per tile ("tiles/R_C.wrl").
std::string formatVrmlScene(const std::vector<std::string>& tileNames, const SceneBounds& bounds,
                            const std::string& comment);

}  // namespace landmesh
