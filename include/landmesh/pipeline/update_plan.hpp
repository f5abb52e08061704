// `landmesh run --update`: which leaf tiles to compute and write again, and
// why, from what the folder's manifest recorded of each tile and the
// hashes of the tiles' inputs now.
//
// A leaf tile's bytes are a function of its own inputs (the heights of its
// mesh window, the colours when they join the simplification, its core's
// texture: tile_input_hash.hpp) and of the seam sides its four edge
// neighbours showed when it was stitched (the merged seam of a pair depends
// on both tiles' sides only; the cut, the seam-end pins and the error
// restoration use the tile's own window). So the manifest keeps, per tile,
// the hash of its inputs, of its own four sides, and of the neighbour sides
// it was stitched with, and a tile is up to date when
//   - its record is there (its files checked),
//   - its inputs hash as recorded, and
//   - every neighbour's recorded side facing it hashes as the side it was
//     stitched with.
// An update runs in rounds: each round computes and writes the tiles that
// are not up to date (their neighbours' sides come from the folder, or from
// the round itself for neighbours computed in it), which records their new
// sides; a neighbour whose seam with them changed is then found out of date
// by the next round. Inputs that did not change give the same sides, so the
// second round finds only seam neighbours and the third none. Any round can
// be interrupted: what is recorded stays consistent, and the next --update
// continues.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

// What the manifest holds of a leaf tile for --update.
struct TileHashes {
  bool present = false;                // a record with intact files
  uint64_t inputs = 0;                 // tileInputHash
  std::array<uint64_t, 4> sides{};     // its own seam sides, by Side (0 where it has no neighbour)
  std::array<uint64_t, 4> stitched{};  // the neighbour sides it was stitched with, by Side
};

enum class UpdateReason : uint8_t {
  kUpToDate = 0,
  kMissing,  // no intact record: never finished, or an update stopped before it
  kInputs,   // its DSM / orthophoto window changed
  kSeam,     // a neighbour's side facing it is not the one it was stitched with
};
const char* updateReasonName(UpdateReason reason);  // "up to date", "missing", "inputs", "seam"

struct TileUpdate {
  UpdateReason reason = UpdateReason::kUpToDate;
  TileKey seamOf;  // with kSeam: the (first, by side order) neighbour whose side changed
};

// The tiles of `plan` that are not up to date, by tile index, given the
// records and the inputs' hashes now (both by tile index). Pure.
std::vector<TileUpdate> tilesOutOfDate(const TilePlan& plan, const std::vector<TileHashes>& records,
                                       const std::vector<uint64_t>& inputsNow);

}  // namespace landmesh
