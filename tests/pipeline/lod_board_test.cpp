// A 3D Tiles level's board releases a parent exactly when its last child
// arrives, whatever the order, with 1, 2 or 4 children at the level's edges.
#include "landmesh/pipeline/lod_board.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace landmesh {
namespace {

TilePlan planOf(int64_t w, int64_t h, int64_t tile) {
  TilePlan p;
  TilingParams t;
  t.tileSize = tile;
  t.overlap = 0;
  EXPECT_TRUE(makeTilePlan(w, h, t, &p).isOk());
  return p;
}

TEST(LodBoard, ReleasesEachParentWithAllItsChildrenInAnyOrder) {
  const TilePlan children = planOf(50, 30, 10);  // 5 x 3 tiles
  const TilePlan parents = planOf(50, 30, 20);   // 3 x 2 tiles
  ASSERT_EQ(children.Nw, 5);
  ASSERT_EQ(children.Nh, 3);
  ASSERT_EQ(parents.Nw, 3);
  ASSERT_EQ(parents.Nh, 2);
  std::vector<int64_t> order(static_cast<std::size_t>(children.tileCount()));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int64_t>(i);
  for (unsigned seed = 0; seed < 20; ++seed) {
    std::shuffle(order.begin(), order.end(), std::mt19937(seed));
    LodBoard board(children, parents);
    std::map<int64_t, std::size_t> released;  // parent index -> children
    for (std::size_t n = 0; n < order.size(); ++n) {
      LodChild c;
      c.key = children.keyOf(order[n]);
      LodJobPtr job = board.add(std::move(c));
      if (!job) continue;
      const int64_t p = parents.indexOf(job->key);
      EXPECT_FALSE(released.count(p)) << "released twice";
      released[p] = job->children.size();
      for (const LodChild& child : job->children) {
        EXPECT_EQ(child.key.row / 2, job->key.row);
        EXPECT_EQ(child.key.col / 2, job->key.col);
      }
    }
    EXPECT_EQ(board.waiting(), 0u);
    ASSERT_EQ(released.size(), 6u);
    // Row 0: 4, 4, 2 children; row 1 (the children's last row alone): 2, 2, 1.
    EXPECT_EQ(released[0], 4u);
    EXPECT_EQ(released[1], 4u);
    EXPECT_EQ(released[2], 2u);
    EXPECT_EQ(released[3], 2u);
    EXPECT_EQ(released[4], 2u);
    EXPECT_EQ(released[5], 1u);
  }
}

}  // namespace
}  // namespace landmesh
