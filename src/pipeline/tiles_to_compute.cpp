#include "landmesh/pipeline/tiles_to_compute.hpp"

#include <algorithm>

namespace landmesh {

std::vector<int64_t> tilesToCompute(const TilePlan& plan, const std::map<int64_t, TileResult>& finished,
                                    bool everyTile, bool byColumns) {
  auto unfinished = [&](TileKey n) {
    return n.row >= 0 && n.col >= 0 && n.row < plan.Nh && n.col < plan.Nw && !finished.count(plan.indexOf(n));
  };
  std::vector<int64_t> out;
  for (int64_t i = 0; i < plan.tileCount(); ++i) {
    const TileKey k = plan.keyOf(i);
    const bool needed = everyTile || !finished.count(i) || unfinished({k.row, k.col - 1}) ||
                        unfinished({k.row, k.col + 1}) || unfinished({k.row - 1, k.col}) ||
                        unfinished({k.row + 1, k.col});
    if (needed) out.push_back(i);
  }
  if (byColumns)
    std::stable_sort(out.begin(), out.end(), [&](int64_t a, int64_t b) {
      const TileKey ka = plan.keyOf(a), kb = plan.keyOf(b);
      return ka.col != kb.col ? ka.col < kb.col : ka.row < kb.row;
    });
  return out;
}

}  // namespace landmesh
