// The write stage's work for one tile whose seams are all merged.
#pragma once

#include <functional>
#include <map>

#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {

struct WrittenTile {
  ResultPtr result;  // never null
  LodChild forParent;  // the tile's piece for its 3D Tiles parent (only with `withLod`)
};

// The calling thread's own TileReader (null with the tile's status set when
// it cannot be opened).
using ReaderForTile = std::function<TileReader*(TileResult&)>;

// Stitches, textures and writes the tile (writeStage). A tile an earlier run
// finished (in `finished`, by tile index) is not written again: its earlier
// result is returned, and with `withLod` its parent's piece is still made.
// A failed tile passes on its status. With `withLod`, a tile that gives its
// parent no piece gives it the reason instead. Does not throw.
WrittenTile writeTileJob(const RunContext& ctx, const ReaderForTile& readerFor, WriteJob& job,
                         const std::map<int64_t, TileResult>& finished, bool withLod);

}  // namespace landmesh
