// tilesOutOfDate: missing records, changed inputs, and seams whose
// neighbour side changed, round after round until nothing is left.
#include "landmesh/pipeline/update_plan.hpp"

#include <gtest/gtest.h>

#include "landmesh/pipeline/tile_work.hpp"

namespace landmesh {
namespace {

TilePlan plan3x4() {
  TilePlan p;
  EXPECT_TRUE(makeTilePlan(400, 300, {100, 4, 1}, &p).isOk());
  return p;  // Nw = 4, Nh = 3
}

// Records of a consistent folder: side s of tile i hashes to 10 * i + s, and
// every tile was stitched with its neighbours' facing sides.
std::vector<TileHashes> consistent(const TilePlan& p) {
  std::vector<TileHashes> r(static_cast<std::size_t>(p.tileCount()));
  for (int64_t i = 0; i < p.tileCount(); ++i) {
    r[i].present = true;
    r[i].inputs = 1000 + i;
    for (int s = 0; s < 4; ++s) r[i].sides[s] = 10 * i + s;
  }
  const int facing[4] = {1, 0, 3, 2};
  for (int64_t i = 0; i < p.tileCount(); ++i) {
    const TileKey k = p.keyOf(i);
    const TileKey around[4] = {{k.row, k.col - 1}, {k.row, k.col + 1}, {k.row - 1, k.col}, {k.row + 1, k.col}};
    for (int s = 0; s < 4; ++s) {
      const TileKey n = around[s];
      if (n.row < 0 || n.col < 0 || n.row >= p.Nh || n.col >= p.Nw) continue;
      r[i].stitched[s] = r[p.indexOf(n)].sides[facing[s]];
    }
  }
  return r;
}

std::vector<uint64_t> inputsOf(const std::vector<TileHashes>& r) {
  std::vector<uint64_t> v;
  for (const auto& t : r) v.push_back(t.inputs);
  return v;
}

int64_t count(const std::vector<TileUpdate>& u, UpdateReason reason) {
  int64_t n = 0;
  for (const auto& t : u) n += t.reason == reason;
  return n;
}

TEST(UpdatePlan, AConsistentFolderIsUpToDate) {
  const TilePlan p = plan3x4();
  const auto r = consistent(p);
  const auto u = tilesOutOfDate(p, r, inputsOf(r));
  EXPECT_EQ(count(u, UpdateReason::kUpToDate), p.tileCount());
}

TEST(UpdatePlan, ChangedInputsThenTheNeighboursWhoseSeamChangedThenNothing) {
  const TilePlan p = plan3x4();
  auto r = consistent(p);
  auto now = inputsOf(r);
  const int64_t changed = p.indexOf({1, 1});
  now[changed] = 7;
  // Round 1: the changed tile only; its neighbours still match the sides it had.
  auto u = tilesOutOfDate(p, r, now);
  EXPECT_EQ(u[changed].reason, UpdateReason::kInputs);
  EXPECT_EQ(count(u, UpdateReason::kUpToDate), p.tileCount() - 1);
  // It is recomputed: new inputs, its west and south sides changed, its east
  // and north sides came out the same.
  r[changed].inputs = 7;
  r[changed].sides[kWest] = 5001;
  r[changed].sides[kSouth] = 5003;
  // Round 2: the west and south neighbours, because of it.
  u = tilesOutOfDate(p, r, now);
  EXPECT_EQ(u[changed].reason, UpdateReason::kUpToDate);
  const int64_t west = p.indexOf({1, 0}), south = p.indexOf({2, 1});
  EXPECT_EQ(u[west].reason, UpdateReason::kSeam);
  EXPECT_EQ(u[west].seamOf, (TileKey{1, 1}));
  EXPECT_EQ(u[south].reason, UpdateReason::kSeam);
  EXPECT_EQ(count(u, UpdateReason::kSeam), 2);
  EXPECT_EQ(count(u, UpdateReason::kUpToDate), p.tileCount() - 2);
  // They are written again, stitched with its new sides (their own the same).
  r[west].stitched[kEast] = 5001;
  r[south].stitched[kNorth] = 5003;
  u = tilesOutOfDate(p, r, now);
  EXPECT_EQ(count(u, UpdateReason::kUpToDate), p.tileCount());
}

TEST(UpdatePlan, MissingRecordsAreComputedAndTheirSeamsCheckedAfterwards) {
  const TilePlan p = plan3x4();
  auto r = consistent(p);
  const int64_t corner = p.indexOf({2, 3});
  r[corner].present = false;
  auto u = tilesOutOfDate(p, r, inputsOf(r));
  EXPECT_EQ(u[corner].reason, UpdateReason::kMissing);
  EXPECT_EQ(count(u, UpdateReason::kUpToDate), p.tileCount() - 1);  // its neighbours wait for its sides
  r[corner].present = true;
  r[corner].sides[kNorth] = 77;  // recomputed: its north side differs from what tile 1_3 was stitched with
  u = tilesOutOfDate(p, r, inputsOf(r));
  EXPECT_EQ(u[p.indexOf({1, 3})].reason, UpdateReason::kSeam);
  EXPECT_EQ(u[p.indexOf({2, 2})].reason, UpdateReason::kUpToDate);
}

TEST(UpdatePlan, ReasonsHaveNames) {
  EXPECT_STREQ(updateReasonName(UpdateReason::kInputs), "inputs");
  EXPECT_STREQ(updateReasonName(UpdateReason::kSeam), "seam");
  EXPECT_STREQ(updateReasonName(UpdateReason::kMissing), "missing");
}

}  // namespace
}  // namespace landmesh
