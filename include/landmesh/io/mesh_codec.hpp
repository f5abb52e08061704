// Compact storage of a tile mesh while it waits for its neighbours: a flat
// binary image of positions and triangles, compressed with zstd.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/core/status.hpp"

namespace landmesh {

// Packs positions and triangles (colours are not kept) with zstd level
// `level`. kRuntime with zstd's message on failure.
Status packMesh(const TileMesh& mesh, std::vector<uint8_t>* out, int level = 1);
// Inverse of packMesh. kRuntime when the bytes are not a packed mesh.
Status unpackMesh(const std::vector<uint8_t>& bytes, TileMesh* mesh);

// Packs a height grid (heights and pixel-centre coordinates, not colours)
// with zstd; heights are byte-shuffled first so that their sign/exponent
// bytes compress well. Exact: unpackGrid gives back the same bits.
Status packGrid(const HeightGrid& grid, std::vector<uint8_t>* out, int level = 1);
Status unpackGrid(const std::vector<uint8_t>& bytes, HeightGrid* grid);

}  // namespace landmesh
