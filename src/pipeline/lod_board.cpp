#include "landmesh/pipeline/lod_board.hpp"

#include <algorithm>

namespace landmesh {

LodJobPtr LodBoard::add(LodChild child) {
  const TileKey pk{child.key.row / 2, child.key.col / 2};
  const int64_t index = parents_.indexOf(pk);
  LodJobPtr& job = waiting_[index];
  if (!job) job = std::make_shared<LodJob>(), job->key = pk;
  job->children.push_back(std::move(child));
  std::size_t expected = 0;
  for (int64_t r = 2 * pk.row; r < std::min(2 * pk.row + 2, children_.Nh); ++r)
    for (int64_t c = 2 * pk.col; c < std::min(2 * pk.col + 2, children_.Nw); ++c) ++expected;
  if (job->children.size() < expected) return nullptr;
  LodJobPtr ready = std::move(job);
  waiting_.erase(index);
  return ready;
}

}  // namespace landmesh
