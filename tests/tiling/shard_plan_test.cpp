#include "landmesh/tiling/shard_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

namespace landmesh {
namespace {

TilePlan tilesPlan(int64_t nw, int64_t nh) {
  TilePlan p;
  EXPECT_TRUE(makeTilePlan(nw * 64, nh * 64, {64, 4, 1}, &p).isOk());
  EXPECT_EQ(p.Nw, nw);
  EXPECT_EQ(p.Nh, nh);
  return p;
}

Status parse(const std::string& text, ShardSpec* spec, ShardEnvironment env = {}) {
  return parseShardSpec(text, env, spec);
}

TEST(ShardSpec, ParsesKOfN) {
  ShardSpec s;
  ASSERT_TRUE(parse("0/4", &s).isOk());
  EXPECT_EQ(s.index, 0);
  EXPECT_EQ(s.count, 4);
  ASSERT_TRUE(parse("3/4", &s).isOk());
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.text(), "3/4");
  ASSERT_TRUE(parse("0/1", &s).isOk());
}

TEST(ShardSpec, RefusesBadValuesInOneLineNamingTheOption) {
  ShardSpec s;
  for (const char* bad : {"4/4", "-1/3", "1/0", "x", "1/", "/3", "1/3/4", "1.5/3", "a/3", "2/-3", "", "0/2000000"}) {
    Status st = parse(bad, &s);
    EXPECT_EQ(st.kind(), StatusKind::kBadInput) << bad;
    EXPECT_EQ(st.message().rfind("--shard " + std::string(bad), 0), 0u) << st.message();
    EXPECT_EQ(st.message().find('\n'), std::string::npos);
  }
  EXPECT_NE(parse("4/4", &s).message().find("0..3"), std::string::npos);
  EXPECT_NE(parse("1/0", &s).message().find("at least 1"), std::string::npos);
}

TEST(ShardSpec, AutoTakesTheEnginesIndex) {
  ShardSpec s;
  ShardEnvironment slurm;
  slurm.slurmArrayTaskId = "2";
  ASSERT_TRUE(parse("auto/4", &s, slurm).isOk());
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
  ShardEnvironment k8s;
  k8s.jobCompletionIndex = "3";
  ASSERT_TRUE(parse("auto/4", &s, k8s).isOk());
  EXPECT_EQ(s.index, 3);
  ShardEnvironment both = slurm;
  both.jobCompletionIndex = "1";
  ASSERT_TRUE(parse("auto/4", &s, both).isOk());
  EXPECT_EQ(s.index, 2);  // Slurm's first
  EXPECT_NE(parse("auto/4", &s).message().find("SLURM_ARRAY_TASK_ID"), std::string::npos);
  ShardEnvironment outside;
  outside.slurmArrayTaskId = "4";
  Status st = parse("auto/4", &s, outside);
  EXPECT_EQ(st.kind(), StatusKind::kBadInput);
  EXPECT_NE(st.message().find("--array=0-3"), std::string::npos) << st.message();
  ShardEnvironment junk;
  junk.jobCompletionIndex = "x";
  EXPECT_EQ(parse("auto/4", &s, junk).kind(), StatusKind::kBadInput);
}

// Tiles of other shards 4-adjacent to each shard's own tiles, counted tile by tile.
std::vector<int64_t> bruteHalo(const TilePlan& plan, const ShardPlan& sp) {
  std::vector<std::set<int64_t>> halo(static_cast<std::size_t>(sp.count));
  for (int64_t r = 0; r < plan.Nh; ++r)
    for (int64_t c = 0; c < plan.Nw; ++c) {
      const int owner = sp.shardOf({r, c});
      const int64_t around[4][2] = {{r, c - 1}, {r, c + 1}, {r - 1, c}, {r + 1, c}};
      for (const auto& a : around) {
        if (a[0] < 0 || a[1] < 0 || a[0] >= plan.Nh || a[1] >= plan.Nw) continue;
        const int other = sp.shardOf({a[0], a[1]});
        if (other != owner) halo[static_cast<std::size_t>(other)].insert(plan.indexOf({r, c}));
      }
    }
  std::vector<int64_t> counts;
  for (auto& h : halo) counts.push_back(static_cast<int64_t>(h.size()));
  return counts;
}

void expectValidShards(const TilePlan& plan, int count, bool lod) {
  SCOPED_TRACE(std::to_string(plan.Nw) + " x " + std::to_string(plan.Nh) + " tiles, " + std::to_string(count) +
               " shards" + (lod ? ", 3D Tiles" : ""));
  ShardPlan sp;
  ASSERT_TRUE(makeShardPlan(plan, count, lod, &sp).isOk());
  ASSERT_EQ(sp.count, count);
  EXPECT_EQ(sp.blockSize, int64_t{1} << sp.blockLevel);
  EXPECT_LE(sp.blockLevel, sp.lodTopLevel);
  EXPECT_GE(sp.blocksW * sp.blockSize, plan.Nw);
  EXPECT_LT((sp.blocksW - 1) * sp.blockSize, plan.Nw);
  // Every tile in exactly one shard, no shard empty, the counts right.
  std::vector<int64_t> tiles(static_cast<std::size_t>(count), 0);
  for (int64_t i = 0; i < plan.tileCount(); ++i) {
    const int s = sp.shardOf(plan.keyOf(i));
    ASSERT_GE(s, 0);
    ASSERT_LT(s, count);
    ++tiles[static_cast<std::size_t>(s)];
  }
  EXPECT_EQ(tiles, sp.shardTiles);
  int64_t largestBlock = 0;
  for (int64_t i = 0; i < sp.blocksW * sp.blocksH; ++i)
    largestBlock = std::max(largestBlock, std::min(plan.Nh - (i / sp.blocksW) * sp.blockSize, sp.blockSize) *
                                              std::min(plan.Nw - (i % sp.blocksW) * sp.blockSize, sp.blockSize));
  for (int s = 0; s < count; ++s) {
    EXPECT_GT(tiles[static_cast<std::size_t>(s)], 0);
    // Contiguous runs with the smallest largest sum are within one block of the mean.
    EXPECT_LE(tiles[static_cast<std::size_t>(s)], (plan.tileCount() + count - 1) / count + largestBlock);
  }
  EXPECT_EQ(sp.shardHalo, bruteHalo(plan, sp));
  // Every level of detail up to the block level lies in one shard.
  for (int level = 0; level <= sp.blockLevel; ++level) {
    const int64_t f = int64_t{1} << level;
    for (int64_t r = 0; r < plan.Nh; ++r)
      for (int64_t c = 0; c < plan.Nw; ++c)
        ASSERT_EQ(sp.shardOf({r, c}), sp.shardOf({(r / f) * f, (c / f) * f}));
  }
  // Blocks of a shard come back in Morton order and are the shard's.
  for (int s = 0; s < count; ++s) {
    const std::vector<TileKey> blocks = sp.blocksOf(s);
    ASSERT_FALSE(blocks.empty());
    for (std::size_t i = 0; i < blocks.size(); ++i) {
      EXPECT_EQ(sp.shardOfBlock(blocks[i].row, blocks[i].col), s);
      if (i > 0) EXPECT_LT(mortonCode(blocks[i - 1].row, blocks[i - 1].col), mortonCode(blocks[i].row, blocks[i].col));
    }
  }
  // A pure function of the plan.
  ShardPlan again;
  ASSERT_TRUE(makeShardPlan(plan, count, lod, &again).isOk());
  EXPECT_EQ(again.blockShard, sp.blockShard);
  EXPECT_EQ(again.blockLevel, sp.blockLevel);
}

TEST(ShardPlan, CoversEveryTileOnceBalancedAndAlignedToTheQuadtree) {
  for (auto [nw, nh] : std::vector<std::pair<int64_t, int64_t>>{{1, 1}, {2, 1}, {3, 5}, {12, 12}, {7, 13},
                                                                 {24, 11}, {48, 23}, {1, 40}, {33, 33}})
    for (int count : {1, 2, 3, 4, 5, 7, 10, 16, 40})
      if (count <= nw * nh)
        for (bool lod : {false, true}) expectValidShards(tilesPlan(nw, nh), count, lod);
}

TEST(ShardPlan, FourShardsOfTwelveByTwelveTilesAreEqual) {
  // 6000 x 6000 pixels at the default tile size.
  ShardPlan sp;
  ASSERT_TRUE(makeShardPlan(tilesPlan(12, 12), 4, false, &sp).isOk());
  EXPECT_EQ(sp.shardTiles, (std::vector<int64_t>{36, 36, 36, 36}));
  EXPECT_EQ(sp.lodTopLevel, 4);
  EXPECT_GE(sp.blockLevel, 1);
}

TEST(ShardPlan, OneShardIsTheWholeQuadtree) {
  ShardPlan sp;
  ASSERT_TRUE(makeShardPlan(tilesPlan(24, 11), 1, true, &sp).isOk());
  EXPECT_EQ(sp.blockLevel, sp.lodTopLevel);
  EXPECT_EQ(sp.blocksW * sp.blocksH, 1);
  EXPECT_EQ(sp.shardHalo, std::vector<int64_t>{0});
}

TEST(ShardPlan, LargeRegionsGetBalancedShardsAndSmallHalos) {
  // A 2 x 10^12-pixel region at the default tile size, on 1000 shards.
  const TilePlan plan = tilesPlan(2762, 2762);
  const double mean = static_cast<double>(plan.tileCount()) / 1000;
  ShardPlan sp;
  ASSERT_TRUE(makeShardPlan(plan, 1000, false, &sp).isOk());
  const int64_t most = *std::max_element(sp.shardTiles.begin(), sp.shardTiles.end());
  const int64_t least = *std::min_element(sp.shardTiles.begin(), sp.shardTiles.end());
  const int64_t halo = *std::max_element(sp.shardHalo.begin(), sp.shardHalo.end());
  EXPECT_LT(static_cast<double>(most), 1.02 * mean);
  EXPECT_GT(static_cast<double>(least), 0.98 * mean);
  EXPECT_LT(static_cast<double>(halo), 0.1 * mean);
  // With levels of detail, larger blocks, so that finish has few parents to build.
  ShardPlan lod;
  ASSERT_TRUE(makeShardPlan(plan, 1000, true, &lod).isOk());
  EXPECT_GT(lod.blockLevel, sp.blockLevel);
  EXPECT_GE(lod.blockLevel, 5);
}

TEST(ShardPlan, MoreShardsThanTilesIsBadInput) {
  ShardPlan sp;
  Status st = makeShardPlan(tilesPlan(2, 2), 5, false, &sp);
  EXPECT_EQ(st.kind(), StatusKind::kBadInput);
  EXPECT_NE(st.message().find("--shard"), std::string::npos);
  EXPECT_EQ(makeShardPlan(tilesPlan(2, 2), 0, false, &sp).kind(), StatusKind::kBadInput);
}

TEST(ShardPlan, MortonCodeInterleavesRowAndColumn) {
  EXPECT_EQ(mortonCode(0, 0), 0u);
  EXPECT_EQ(mortonCode(0, 1), 1u);
  EXPECT_EQ(mortonCode(1, 0), 2u);
  EXPECT_EQ(mortonCode(1, 1), 3u);
  EXPECT_EQ(mortonCode(0, 2), 4u);
  EXPECT_EQ(mortonCode(2, 2), 12u);
}

}  // namespace
}  // namespace landmesh
