// LodBoard: one 3D Tiles level's board in the flow graph. The finished
// tiles of level L arrive in any order; as soon as a parent of level L + 1
// has all its children (4, or 2 or 1 on the level's east and south edges),
// they leave together as the parent's job. Not thread safe: the graph runs
// it in a serial node.
#pragma once

#include <cstdint>
#include <map>

#include "landmesh/pipeline/tile_work.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

class LodBoard {
 public:
  // `children`: level L's plan; `parents`: level L + 1's (2 x 2 coarser).
  LodBoard(const TilePlan& children, const TilePlan& parents) : children_(children), parents_(parents) {}

  // Takes a child (failed or not). Returns its parent's job when this was
  // the parent's last child, null otherwise.
  LodJobPtr add(LodChild child);

  // Parents with some but not all of their children, now.
  std::size_t waiting() const { return waiting_.size(); }

 private:
  TilePlan children_, parents_;
  std::map<int64_t, LodJobPtr> waiting_;  // by parent index
};

}  // namespace landmesh
