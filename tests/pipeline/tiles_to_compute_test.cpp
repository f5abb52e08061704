// --resume's selection: the unfinished tiles and the finished neighbours
// whose seams they need, in the order tiles stream.
#include "landmesh/pipeline/tiles_to_compute.hpp"

#include <gtest/gtest.h>

namespace landmesh {
namespace {

TilePlan plan4x3() {  // Nw = 4, Nh = 3
  TilePlan p;
  TilingParams t;
  t.tileSize = 10;
  t.overlap = 2;
  EXPECT_TRUE(makeTilePlan(40, 30, t, &p).isOk());
  return p;
}

std::map<int64_t, TileResult> finishedAllBut(const TilePlan& p, std::vector<int64_t> missing) {
  std::map<int64_t, TileResult> f;
  for (int64_t i = 0; i < p.tileCount(); ++i)
    if (std::find(missing.begin(), missing.end(), i) == missing.end()) f[i].key = p.keyOf(i);
  return f;
}

TEST(TilesToCompute, NewRunComputesEveryTileRowByRow) {
  const TilePlan p = plan4x3();
  ASSERT_EQ(p.Nw, 4);
  ASSERT_EQ(p.Nh, 3);
  const std::vector<int64_t> all = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  EXPECT_EQ(tilesToCompute(p, {}, false, false), all);
  const std::vector<int64_t> byColumns = {0, 4, 8, 1, 5, 9, 2, 6, 10, 3, 7, 11};
  EXPECT_EQ(tilesToCompute(p, {}, false, true), byColumns);
}

TEST(TilesToCompute, ResumeTakesTheUnfinishedTilesAndTheirFourNeighbours) {
  const TilePlan p = plan4x3();
  // Tile 1_1 (index 5) unfinished: it and 1_0, 1_2, 0_1, 2_1; not the diagonals.
  EXPECT_EQ(tilesToCompute(p, finishedAllBut(p, {5}), false, false), (std::vector<int64_t>{1, 4, 5, 6, 9}));
  // A corner tile: 0_3 (index 3) with 0_2 and 1_3.
  EXPECT_EQ(tilesToCompute(p, finishedAllBut(p, {3}), false, false), (std::vector<int64_t>{2, 3, 7}));
  EXPECT_EQ(tilesToCompute(p, finishedAllBut(p, {3}), false, true), (std::vector<int64_t>{2, 3, 7}));
  EXPECT_TRUE(tilesToCompute(p, finishedAllBut(p, {}), false, false).empty());
}

TEST(TilesToCompute, EveryTileWhenParentsAreMade) {
  const TilePlan p = plan4x3();
  EXPECT_EQ(tilesToCompute(p, finishedAllBut(p, {5}), true, false).size(), 12u);
  EXPECT_EQ(tilesToCompute(p, finishedAllBut(p, {}), true, false).size(), 12u);
}

}  // namespace
}  // namespace landmesh
