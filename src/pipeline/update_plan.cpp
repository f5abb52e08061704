#include "landmesh/pipeline/update_plan.hpp"

namespace landmesh {

const char* updateReasonName(UpdateReason reason) {
  switch (reason) {
    case UpdateReason::kMissing: return "missing";
    case UpdateReason::kInputs: return "inputs";
    case UpdateReason::kSeam: return "seam";
    default: return "up to date";
  }
}

std::vector<TileUpdate> tilesOutOfDate(const TilePlan& plan, const std::vector<TileHashes>& records,
                                       const std::vector<uint64_t>& inputsNow) {
  std::vector<TileUpdate> out(static_cast<std::size_t>(plan.tileCount()));
  for (int64_t i = 0; i < plan.tileCount(); ++i) {
    const TileHashes& r = records[static_cast<std::size_t>(i)];
    TileUpdate& u = out[static_cast<std::size_t>(i)];
    if (!r.present) {
      u.reason = UpdateReason::kMissing;
      continue;
    }
    if (r.inputs != inputsNow[static_cast<std::size_t>(i)]) {
      u.reason = UpdateReason::kInputs;
      continue;
    }
    // Sides in the order west, east, north, south; the neighbour's facing
    // side is the opposite one.
    const TileKey k = plan.keyOf(i);
    const TileKey around[4] = {{k.row, k.col - 1}, {k.row, k.col + 1}, {k.row - 1, k.col}, {k.row + 1, k.col}};
    const int facing[4] = {1, 0, 3, 2};
    for (int s = 0; s < 4; ++s) {
      const TileKey n = around[s];
      if (n.row < 0 || n.col < 0 || n.row >= plan.Nh || n.col >= plan.Nw) continue;
      const TileHashes& other = records[static_cast<std::size_t>(plan.indexOf(n))];
      // A neighbour without a record is computed in this round; this tile's
      // seam with it is checked in the next one.
      if (!other.present || other.sides[static_cast<std::size_t>(facing[s])] == r.stitched[static_cast<std::size_t>(s)])
        continue;
      u.reason = UpdateReason::kSeam;
      u.seamOf = n;
      break;
    }
  }
  return out;
}

}  // namespace landmesh
