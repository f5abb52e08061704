// Exact binary images of what one shard leaves in its output folder for the
// other shards and for `landmesh finish`: the seam sides of its border tiles
// (so that a neighbour shard can stitch against them without computing the
// tile again) and the 3D Tiles pieces of its blocks' roots (so that finish
// can build the levels above). Every double, float and flag comes back with
// the same bits, so what is built from an unpacked image has the same bytes
// as what is built from the original in one process. Images are zstd
// frames behind a magic number, a format version and a checksum of the raw
// image: a truncated or foreign file is refused, never misread.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "landmesh/core/status.hpp"
#include "landmesh/lod/lod_parent.hpp"
#include "landmesh/stitch/stitch_seam.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

// The seam sides of tile `key` as its cut stage extracted them, by side
// (west, east, north, south; empty where the tile shows none).
using SeamSides = std::array<std::vector<SeamPoint>, 4>;

Status packSeamSides(TileKey key, const SeamSides& sides, std::string* out);
// kRuntime ("not a landmesh seam image", "... is corrupt") on bad bytes.
Status unpackSeamSides(std::string_view bytes, TileKey* key, SeamSides* sides);

Status packLodPiece(const LodPiece& piece, std::string* out);
Status unpackLodPiece(std::string_view bytes, LodPiece* piece);

}  // namespace landmesh
