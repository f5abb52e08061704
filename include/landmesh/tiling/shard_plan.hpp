// Shards of a run: which tiles `landmesh run --shard K/N` computes.
//
// A shard is a set of square blocks of 2^m x 2^m tiles (m: the plan's block
// level), aligned to the 3D Tiles quadtree: block (br, bc) is exactly the
// level-m parent tile (br, bc) of lod_parent.hpp, so every level of detail
// up to m lies in one shard, and `landmesh finish` builds the levels above.
// Blocks are taken in Morton (Z) order and cut into N contiguous runs of
// nearly equal tile counts (each within one block of the mean), so a shard
// is compact and the shards are balanced by tiles. m is chosen to make the
// run's critical path shortest, in units of one leaf tile's work: the
// largest shard's own tiles plus its halo (the tiles of other shards beside
// its own, whose seams it may have to compute); with levels of detail, each
// own tile also carries its share of the shard's parents (a third of a
// parent per leaf), and the parents above the blocks, which `landmesh
// finish` builds alone, are added (each about kParentCostInTiles leaves'
// work); ties go to larger blocks.
// Everything here is a pure function of the plan (Nw x Nh tiles), N and
// whether there are levels of detail: every machine of a cluster computes
// the same shards.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "landmesh/core/status.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

// The most shards a run may have (a bound on bookkeeping, far above any cluster's array).
constexpr int kMaxShards = 1000000;

// Shard `index` of `count` (0 <= index < count).
struct ShardSpec {
  int index = 0;
  int count = 1;
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// The job engines' task index variables (unset: nullopt). Kept apart from
// the process environment so that parsing stays a pure function.
struct ShardEnvironment {
  std::optional<std::string> slurmArrayTaskId;  // SLURM_ARRAY_TASK_ID
  std::optional<std::string> jobCompletionIndex;  // JOB_COMPLETION_INDEX (Kubernetes Indexed Job)
  static ShardEnvironment fromProcess();
};

// Parses --shard: "K/N" (decimal, 0 <= K < N, N >= 1) or "auto/N", where K
// comes from SLURM_ARRAY_TASK_ID, else JOB_COMPLETION_INDEX. kBadInput with
// one line naming --shard for anything else (K out of range, N < 1, no
// index in the environment, a number that does not parse, N > kMaxShards).
Status parseShardSpec(const std::string& text, const ShardEnvironment& env, ShardSpec* out);

struct ShardPlan {
  int count = 1;
  int blockLevel = 0;     // m: blocks are level-m 3D Tiles parents
  int64_t blockSize = 1;  // 2^m tiles on a side (the last row/column of blocks may be partial)
  int64_t blocksW = 1, blocksH = 1;
  int lodTopLevel = 0;    // the level whose plan is a single tile (3D Tiles root), >= blockLevel
  std::vector<int> blockShard;     // by block index (row-major, blocksW x blocksH)
  std::vector<int64_t> shardTiles;  // tiles of each shard
  std::vector<int64_t> shardHalo;   // tiles of other shards beside each shard's own

  int shardOfBlock(int64_t br, int64_t bc) const { return blockShard[static_cast<std::size_t>(br * blocksW + bc)]; }
  int shardOf(TileKey k) const { return shardOfBlock(k.row / blockSize, k.col / blockSize); }
  // The blocks of `shard` (level-m tile keys), in Morton order.
  std::vector<TileKey> blocksOf(int shard) const;
};

// A 3D Tiles parent costs about three leaf tiles' work (all stages): it has
// as many sampled pixels as a leaf, welded from four finished meshes (6000 x
// 6000 town, 2 cores: 0.13 thread-s per leaf, 0.2 to 0.6 per parent).
constexpr double kParentCostInTiles = 3.0;

// Cuts `plan` into `count` shards (`levelsOfDetail`: the run writes 3D
// Tiles). kBadInput naming --shard when count < 1 or count exceeds the
// plan's tiles (a shard would be empty).
Status makeShardPlan(const TilePlan& plan, int count, bool levelsOfDetail, ShardPlan* out);

// The Morton (Z-order) code of a block: bits of row and column interleaved.
uint64_t mortonCode(int64_t row, int64_t col);

}  // namespace landmesh
