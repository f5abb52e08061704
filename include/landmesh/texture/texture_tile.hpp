// Step 6 of the method: texture mapping (Liu et al. section III.F).
//
// Colour is cut into core tiles without overlap and stored as one JPEG per
// tile; texture coordinates are the projection of each vertex onto its
// core's ground extent (equation (5)):
//   u = (x - xmin) / (xmax - xmin),  v = (y - ymin) / (ymax - ymin)
// with v pointing north (up), as OBJ and VRML expect; glTF flips v.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/core/status.hpp"

namespace landmesh {

struct Uv {
  float u = 0, v = 0;
};

// Texture coordinates of every vertex of `mesh` on the ground extent `core`
// (raster frame metres). Vertices of a cut tile lie inside the core, so
// u, v are in [0, 1].
std::vector<Uv> projectTextureCoordinates(const TileMesh& mesh, const Rect& core);

// Encodes an RGB image (row 0 at the top, interleaved) as baseline JPEG with
// TurboJPEG, quality 1..100, 4:2:0 chroma. Uses one TurboJPEG handle per
// calling thread. kRuntime with TurboJPEG's message on failure.
Status encodeJpeg(const uint8_t* rgb, int width, int height, int quality, std::vector<uint8_t>* out);

// Decodes a JPEG into RGB (row 0 at the top). kRuntime on failure.
Status decodeJpeg(const std::vector<uint8_t>& jpeg, std::vector<uint8_t>* rgb, int* width, int* height);

}  // namespace landmesh
