// A tile's mesh put on the globe for 3D Tiles: every vertex at the ECEF
// position PROJ gives for its (easting, northing, height), expressed in an
// east-north-up frame at the tile's centre (geo/local_frame.hpp), so that
// the glb's positions stay small and the tile's transform is exact.
#pragma once

#include "landmesh/core/mesh.hpp"
#include "landmesh/core/status.hpp"
#include "landmesh/geo/georeference.hpp"
#include "landmesh/geo/local_frame.hpp"

namespace landmesh {

struct GlobeTile {
  LocalFrame frame;  // east-north-up at the core's centre, at the mesh's middle height
  TileMesh mesh;     // positions in frame coordinates (east, north, up; metres); triangles as given, no colours
  // The positions' extent in frame coordinates; lo > hi (no point) for a
  // mesh without vertices.
  Vec3 lo{1, 1, 1}, hi{-1, -1, -1};
  bool empty() const { return lo.x > hi.x; }
};

// Places `mesh`, in the raster frame (x = E - x0, y = N - y0, z = height
// in the DSM's vertical datum; metres), whose tile core is `core` (raster
// frame), through `geo`. Each vertex is projected by PROJ on its own (no
// interpolation), so its error is PROJ's and double rounding's
// (nanometres). kRuntime naming the point when PROJ cannot place one.
Status placeOnGlobe(const TileMesh& mesh, const Rect& core, double x0, double y0, const Georeference& geo,
                    GlobeTile* out);

}  // namespace landmesh
