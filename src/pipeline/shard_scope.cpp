#include "landmesh/pipeline/shard_scope.hpp"

#include <algorithm>

namespace landmesh {
namespace {

// The 4-neighbours of tile `k` inside the plan.
template <class F>
void forEachNeighbour(const TilePlan& plan, TileKey k, F&& f) {
  const TileKey around[4] = {{k.row, k.col - 1}, {k.row, k.col + 1}, {k.row - 1, k.col}, {k.row + 1, k.col}};
  for (const TileKey& n : around)
    if (n.row >= 0 && n.col >= 0 && n.row < plan.Nh && n.col < plan.Nw) f(plan.indexOf(n));
}

}  // namespace

ShardScope makeShardScope(const TilePlan& plan, const ShardPlan& shards, int shard) {
  ShardScope s;
  s.shard = shard;
  const auto n = static_cast<std::size_t>(plan.tileCount());
  s.roles.assign(n, TileRole::kOutside);
  s.edge.assign(n, 0);
  for (int64_t i = 0; i < plan.tileCount(); ++i)
    if (shards.shardOf(plan.keyOf(i)) == shard) s.roles[static_cast<std::size_t>(i)] = TileRole::kOwn, ++s.ownTiles;
  for (int64_t i = 0; i < plan.tileCount(); ++i) {
    if (!s.owns(i)) continue;
    forEachNeighbour(plan, plan.keyOf(i), [&](int64_t j) {
      if (s.owns(j)) return;
      s.roles[static_cast<std::size_t>(j)] = TileRole::kHalo;
      s.edge[static_cast<std::size_t>(i)] = 1;
    });
  }
  return s;
}

std::vector<int64_t> shardTilesToCompute(const TilePlan& plan, const ShardScope& scope,
                                         const std::map<int64_t, TileResult>& finished, bool everyTile,
                                         bool byColumns, const std::function<bool(int64_t)>& seamParked) {
  const int64_t count = plan.tileCount();
  std::vector<char> computed(static_cast<std::size_t>(count), 0);
  for (int64_t i = 0; i < count; ++i) {
    if (!scope.owns(i)) continue;
    bool needed = everyTile || !finished.count(i) || (scope.isEdge(i) && !seamParked(i));
    forEachNeighbour(plan, plan.keyOf(i), [&](int64_t j) { needed = needed || (scope.owns(j) && !finished.count(j)); });
    computed[static_cast<std::size_t>(i)] = needed;
  }
  for (int64_t i = 0; i < count; ++i) {
    if (scope.role(i) != TileRole::kHalo) continue;
    bool needed = false;
    // Only an own tile that is written (or feeds its parent) needs its halo's
    // seams; one computed for its own seams only does not.
    forEachNeighbour(plan, plan.keyOf(i), [&](int64_t j) {
      needed = needed || (scope.owns(j) && (everyTile || !finished.count(j)));
    });
    computed[static_cast<std::size_t>(i)] = needed;
  }
  std::vector<int64_t> order;
  for (int64_t i = 0; i < count; ++i)
    if (computed[static_cast<std::size_t>(i)]) order.push_back(i);
  auto streamOrder = [&](int64_t a, int64_t b) {
    const TileKey ka = plan.keyOf(a), kb = plan.keyOf(b);
    if (byColumns) return ka.col != kb.col ? ka.col < kb.col : ka.row < kb.row;
    return a < b;
  };
  auto edgeFirst = [&](int64_t a, int64_t b) {
    const bool ea = scope.owns(a) && scope.isEdge(a), eb = scope.owns(b) && scope.isEdge(b);
    return ea != eb ? ea : streamOrder(a, b);
  };
  std::sort(order.begin(), order.end(), edgeFirst);
  return order;
}

}  // namespace landmesh
