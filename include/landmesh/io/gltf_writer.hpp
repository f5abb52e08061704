// glTF 2.0 binary (.glb) of one tile.
//
// Frame (docs/contracts.md): glTF is y-up, a vertex of the raster frame (x = E - x0,
// y = N - y0, z = height; metres) is written as (x, z, -y). That map is a
// proper rotation, so triangles counter-clockwise seen from above stay
// counter-clockwise (front-facing) seen from +y. Positions are float32
// relative to the tile's bounding-box centre, which is the node's
// translation (a double in the JSON), so float32 keeps sub-millimetre
// precision however far the tile lies from the origin. `asset.extras` holds
// the run's origin [x0, y0, z0] and the tile name. A tile of a 3D Tiles
// tileset (TileText::tileFrame) is given in its tile's east-north-up frame
// instead (x east, y north, z up, metres from the tile's centre), written
// the same way, (east, up, -north).
//
// Texture: glTF's v = 0 is the top of the image, landmesh's Uv has v
// pointing north (v = 0 at the bottom, as OBJ and VRML), so TEXCOORD_0 is
// (u, 1 - v). The JPEG is embedded in the binary chunk (image/jpeg), sampled
// with clamp-to-edge; the material is pbrMetallicRoughness with metallic 0,
// roughness 1; untextured tiles get a grey baseColorFactor.
//
// References: glTF 2.0 specification (Khronos, 2021), KHR_mesh_quantization,
// EXT_meshopt_compression (meshoptimizer's vertex/index codecs).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/io/tile_formats.hpp"
#include "landmesh/texture/texture_tile.hpp"

namespace landmesh {

struct GlbOptions {
  // KHR_mesh_quantization (required extension): positions as normalized
  // int16 with the node's uniform scale = half the largest bounding-box
  // extent (error <= scale / 65534 per axis, 1.5 mm on a 100 m tile), UVs
  // as normalized uint16 (error <= 1 / 131070).
  bool quantize = false;
  // EXT_meshopt_compression (required extension; the fallback buffer has no
  // data): vertex and index streams encoded with meshoptimizer. Ignored when
  // landmesh was built without meshoptimizer (see glbMeshoptAvailable()).
  bool meshopt = false;
};

// The largest difference, per axis, between a position given to formatGlb
// and the one a reader decodes (metres), for a mesh whose positions span
// the box [lo, hi]: float32 rounding of positions relative to the box's
// centre, or with `quantize` the 16-bit grid over the largest extent.
double glbPositionError(const Vec3& lo, const Vec3& hi, const GlbOptions& options);

// True when this build links meshoptimizer, i.e. GlbOptions::meshopt works.
bool glbMeshoptAvailable();

// The .glb bytes of one tile. `uv` is empty (untextured) or one per vertex;
// `jpeg` is null/empty (untextured) or the tile's JPEG, embedded as is; the
// tile is textured only when both are given. `tile.name` names the node and
// mesh, `tile.origin` goes to asset.extras. A tile without triangles gives a
// valid glb with an empty node. Deterministic: same input, same bytes.
std::string formatGlb(const TileMesh& mesh, const std::vector<Uv>& uv, const std::vector<uint8_t>* jpeg,
                      const TileText& tile, const GlbOptions& options);

}  // namespace landmesh
