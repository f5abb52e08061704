#include "landmesh/pipeline/shard_scope.hpp"

#include <gtest/gtest.h>

#include <set>

namespace landmesh {
namespace {

struct Sharded {
  TilePlan plan;
  ShardPlan shards;
};

// 8 x 8 tiles in 4 shards.
Sharded sharded() {
  Sharded s;
  EXPECT_TRUE(makeTilePlan(8 * 64, 8 * 64, {64, 4, 1}, &s.plan).isOk());
  EXPECT_TRUE(makeShardPlan(s.plan, 4, false, &s.shards).isOk());
  return s;
}

bool touches(const TilePlan& plan, int64_t a, int64_t b) {
  const TileKey ka = plan.keyOf(a), kb = plan.keyOf(b);
  return std::abs(ka.row - kb.row) + std::abs(ka.col - kb.col) == 1;
}

TEST(ShardScope, OwnTilesHaloAndEdges) {
  const Sharded s = sharded();
  for (int k = 0; k < 4; ++k) {
    const ShardScope scope = makeShardScope(s.plan, s.shards, k);
    EXPECT_EQ(scope.ownTiles, s.shards.shardTiles[static_cast<std::size_t>(k)]);
    int64_t halo = 0;
    for (int64_t i = 0; i < s.plan.tileCount(); ++i) {
      const bool own = s.shards.shardOf(s.plan.keyOf(i)) == k;
      bool besideOwn = false, besideOther = false;
      for (int64_t j = 0; j < s.plan.tileCount(); ++j) {
        if (!touches(s.plan, i, j)) continue;
        (s.shards.shardOf(s.plan.keyOf(j)) == k ? besideOwn : besideOther) = true;
      }
      EXPECT_EQ(scope.owns(i), own);
      EXPECT_EQ(scope.role(i) == TileRole::kHalo, !own && besideOwn);
      EXPECT_EQ(scope.isEdge(i), own && besideOther);
      halo += scope.role(i) == TileRole::kHalo;
    }
    EXPECT_EQ(halo, s.shards.shardHalo[static_cast<std::size_t>(k)]);
  }
}

TEST(ShardScope, AFreshShardReadsItsEdgeFirstThenTheRestAndItsHaloInStreamOrder) {
  const Sharded s = sharded();
  const ShardScope scope = makeShardScope(s.plan, s.shards, 1);
  const auto order = shardTilesToCompute(s.plan, scope, {}, false, false, [](int64_t) { return false; });
  std::set<int64_t> seen(order.begin(), order.end());
  ASSERT_EQ(seen.size(), order.size());
  for (int64_t i = 0; i < s.plan.tileCount(); ++i) EXPECT_EQ(seen.count(i) == 1, scope.role(i) != TileRole::kOutside);
  std::size_t edges = 0;
  while (edges < order.size() && scope.owns(order[edges]) && scope.isEdge(order[edges])) ++edges;
  for (std::size_t i = edges; i < order.size(); ++i) EXPECT_FALSE(scope.owns(order[i]) && scope.isEdge(order[i]));
  EXPECT_GT(edges, 0u);
  EXPECT_TRUE(std::is_sorted(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(edges)));
  EXPECT_TRUE(std::is_sorted(order.begin() + static_cast<std::ptrdiff_t>(edges), order.end()));
  // By columns: the same tiles, column-major within each part.
  const auto byColumns = shardTilesToCompute(s.plan, scope, {}, false, true, [](int64_t) { return false; });
  EXPECT_EQ(std::set<int64_t>(byColumns.begin(), byColumns.end()), seen);
  for (std::size_t i = edges + 1; i < byColumns.size(); ++i)
    EXPECT_LE(s.plan.keyOf(byColumns[i - 1]).col, s.plan.keyOf(byColumns[i]).col);
}

TEST(ShardScope, AResumedShardComputesOnlyWhatItsUnfinishedTilesNeed) {
  const Sharded s = sharded();
  const ShardScope scope = makeShardScope(s.plan, s.shards, 0);
  std::map<int64_t, TileResult> finished;
  for (int64_t i = 0; i < s.plan.tileCount(); ++i)
    if (scope.owns(i)) finished[i] = TileResult{};
  auto parked = [](int64_t) { return true; };
  EXPECT_TRUE(shardTilesToCompute(s.plan, scope, finished, false, false, parked).empty());
  // Every own tile again with 3D Tiles (parents come from all children), and the halo.
  EXPECT_EQ(shardTilesToCompute(s.plan, scope, finished, true, false, parked).size(),
            static_cast<std::size_t>(scope.ownTiles + s.shards.shardHalo[0]));
  // One unfinished edge tile: it, its own neighbours (for their seams) and its halo neighbours.
  int64_t edge = -1;
  for (int64_t i = 0; i < s.plan.tileCount() && edge < 0; ++i)
    if (scope.isEdge(i)) edge = i;
  finished.erase(edge);
  const auto order = shardTilesToCompute(s.plan, scope, finished, false, false, parked);
  std::set<int64_t> expected{edge};
  for (int64_t j = 0; j < s.plan.tileCount(); ++j)
    if (touches(s.plan, edge, j)) expected.insert(j);
  EXPECT_EQ(std::set<int64_t>(order.begin(), order.end()), expected);
  EXPECT_EQ(order.front(), edge);
  // A finished edge tile whose seam image is missing is computed again, without its halo.
  finished[edge] = TileResult{};
  const auto again = shardTilesToCompute(s.plan, scope, finished, false, false, [&](int64_t i) { return i != edge; });
  EXPECT_EQ(again, std::vector<int64_t>{edge});
}

}  // namespace
}  // namespace landmesh
