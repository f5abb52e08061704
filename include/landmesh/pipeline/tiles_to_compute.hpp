// Which tiles a run computes, and in which order they enter the flow graph.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "landmesh/pipeline/tile_work.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

// The tile indices of `plan` to compute, in the order they are to be read.
// `finished`: the tiles an earlier run finished (--resume; empty for a new
// run), by tile index. A tile is computed when it is not finished, when a
// neighbour (west, east, north, south) is not finished (that neighbour
// needs its seam), or always with `everyTile` (3D Tiles: parents are made
// from all their children; the finished ones are computed again but not
// written again). The order is row by row, or with `byColumns` column by
// column (north to south, then the next column east).
std::vector<int64_t> tilesToCompute(const TilePlan& plan, const std::map<int64_t, TileResult>& finished,
                                    bool everyTile, bool byColumns);

}  // namespace landmesh
