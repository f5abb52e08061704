#include "landmesh/tiling/shard_plan.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <numeric>

namespace landmesh {
namespace {

int64_t ceilDiv(int64_t a, int64_t b) { return (a + b - 1) / b; }

// A whole decimal number (an optional leading '-'), nothing else.
bool parseInt(const std::string& s, int64_t* out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, *out);
  return ec == std::errc() && ptr == end;
}

// Blocks of level m in Morton order, with their tile counts.
struct Blocks {
  int64_t size = 1, w = 1, h = 1;
  std::vector<int64_t> order;   // block indices (row-major) in Morton order
  std::vector<int64_t> tiles;   // tile count by block index
};

Blocks blocksAt(const TilePlan& plan, int m) {
  Blocks b;
  b.size = int64_t{1} << m;
  b.w = ceilDiv(plan.Nw, b.size);
  b.h = ceilDiv(plan.Nh, b.size);
  b.order.resize(static_cast<std::size_t>(b.w * b.h));
  std::iota(b.order.begin(), b.order.end(), 0);
  std::sort(b.order.begin(), b.order.end(), [&](int64_t x, int64_t y) {
    return mortonCode(x / b.w, x % b.w) < mortonCode(y / b.w, y % b.w);
  });
  b.tiles.resize(b.order.size());
  for (int64_t i = 0; i < b.w * b.h; ++i) {
    const int64_t br = i / b.w, bc = i % b.w;
    const int64_t rows = std::min(plan.Nh, (br + 1) * b.size) - br * b.size;
    const int64_t cols = std::min(plan.Nw, (bc + 1) * b.size) - bc * b.size;
    b.tiles[static_cast<std::size_t>(i)] = rows * cols;
  }
  return b;
}

// Exactly `count` contiguous runs (in Morton order): run s ends at the block
// boundary nearest to (s + 1) / count of all tiles, so every run is within
// one block of the mean.
std::vector<int> partitionBlocks(const Blocks& b, int count) {
  const int64_t n = static_cast<int64_t>(b.order.size());
  std::vector<int64_t> prefix(static_cast<std::size_t>(n) + 1, 0);  // tiles of the first i blocks
  for (int64_t i = 0; i < n; ++i)
    prefix[static_cast<std::size_t>(i) + 1] = prefix[static_cast<std::size_t>(i)] + b.tiles[static_cast<std::size_t>(b.order[static_cast<std::size_t>(i)])];
  const int64_t total = prefix.back();
  std::vector<int> shard(b.tiles.size(), 0);
  int64_t begin = 0;
  for (int s = 0; s < count; ++s) {
    int64_t end = n;
    if (s + 1 < count) {
      // The first boundary at or past the target, or the one before it when
      // nearer; at least one block per run, and one left for each later run.
      // (prefix * count is compared with total * (s + 1): integers only.)
      const int64_t target = total * (s + 1);
      const int64_t last = n - (count - s - 1);
      auto scaled = [&](int64_t i) { return prefix[static_cast<std::size_t>(i)] * count; };
      end = begin + 1;
      while (end < last && scaled(end) < target) ++end;
      if (end > begin + 1 && target - scaled(end - 1) < scaled(end) - target) --end;
    }
    for (int64_t i = begin; i < end; ++i) shard[static_cast<std::size_t>(b.order[static_cast<std::size_t>(i)])] = s;
    begin = end;
  }
  return shard;
}

// Halo tiles of each shard: tiles of other shards 4-adjacent to one of its
// own. Only the border tiles of each block can be someone's halo.
std::vector<int64_t> haloCounts(const TilePlan& plan, const Blocks& b, const std::vector<int>& shard, int count) {
  std::vector<int64_t> halo(static_cast<std::size_t>(count), 0);
  auto ownerOf = [&](int64_t row, int64_t col) {
    return shard[static_cast<std::size_t>((row / b.size) * b.w + col / b.size)];
  };
  auto visit = [&](int64_t row, int64_t col, int owner) {
    int seen[4];
    int n = 0;
    const int64_t around[4][2] = {{row, col - 1}, {row, col + 1}, {row - 1, col}, {row + 1, col}};
    for (const auto& a : around) {
      if (a[0] < 0 || a[1] < 0 || a[0] >= plan.Nh || a[1] >= plan.Nw) continue;
      const int other = ownerOf(a[0], a[1]);
      if (other == owner || std::find(seen, seen + n, other) != seen + n) continue;
      seen[n++] = other;
      ++halo[static_cast<std::size_t>(other)];
    }
  };
  for (int64_t i = 0; i < b.w * b.h; ++i) {
    const int64_t r0 = (i / b.w) * b.size, c0 = (i % b.w) * b.size;
    const int64_t r1 = std::min(plan.Nh, r0 + b.size), c1 = std::min(plan.Nw, c0 + b.size);
    const int owner = shard[static_cast<std::size_t>(i)];
    for (int64_t r = r0; r < r1; ++r) {
      if (r == r0 || r == r1 - 1) {
        for (int64_t c = c0; c < c1; ++c) visit(r, c, owner);
      } else {
        visit(r, c0, owner);
        if (c1 - 1 > c0) visit(r, c1 - 1, owner);
      }
    }
  }
  return halo;
}

}  // namespace

ShardEnvironment ShardEnvironment::fromProcess() {
  ShardEnvironment env;
  if (const char* v = std::getenv("SLURM_ARRAY_TASK_ID")) env.slurmArrayTaskId = v;
  if (const char* v = std::getenv("JOB_COMPLETION_INDEX")) env.jobCompletionIndex = v;
  return env;
}

Status parseShardSpec(const std::string& text, const ShardEnvironment& env, ShardSpec* out) {
  const std::string what = "--shard " + text;
  const std::size_t slash = text.find('/');
  int64_t k = 0, n = 0;
  if (slash == std::string::npos || !parseInt(text.substr(slash + 1), &n))
    return Status::badInput(what + ": expected K/N (shard K of N, 0 <= K < N) or auto/N");
  if (n < 1) return Status::badInput(what + ": N must be at least 1");
  if (n > kMaxShards) return Status::badInput(what + ": N must be at most " + std::to_string(kMaxShards));
  const std::string left = text.substr(0, slash);
  if (left == "auto") {
    const char* var = env.slurmArrayTaskId ? "SLURM_ARRAY_TASK_ID" : "JOB_COMPLETION_INDEX";
    const std::optional<std::string>& value = env.slurmArrayTaskId ? env.slurmArrayTaskId : env.jobCompletionIndex;
    if (!value)
      return Status::badInput(what + ": neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set (give K/N)");
    if (!parseInt(*value, &k))
      return Status::badInput(what + ": " + var + "=" + *value + " is not a task index");
    if (k < 0 || k >= n)
      return Status::badInput(what + ": " + var + "=" + *value + " is outside 0.." + std::to_string(n - 1) +
                              " (number the tasks from 0, e.g. sbatch --array=0-" + std::to_string(n - 1) + ")");
  } else {
    if (!parseInt(left, &k)) return Status::badInput(what + ": expected K/N (shard K of N, 0 <= K < N) or auto/N");
    if (k < 0 || k >= n)
      return Status::badInput(what + ": K must be in 0.." + std::to_string(n - 1) + " (shards count from 0)");
  }
  out->index = static_cast<int>(k);
  out->count = static_cast<int>(n);
  return Status::ok();
}

uint64_t mortonCode(int64_t row, int64_t col) {
  uint64_t code = 0;
  for (int bit = 0; bit < 32; ++bit) {
    code |= ((static_cast<uint64_t>(col) >> bit) & 1u) << (2 * bit);
    code |= ((static_cast<uint64_t>(row) >> bit) & 1u) << (2 * bit + 1);
  }
  return code;
}

std::vector<TileKey> ShardPlan::blocksOf(int shard) const {
  std::vector<TileKey> blocks;
  for (int64_t i = 0; i < blocksW * blocksH; ++i)
    if (blockShard[static_cast<std::size_t>(i)] == shard) blocks.push_back({i / blocksW, i % blocksW});
  std::sort(blocks.begin(), blocks.end(),
            [](TileKey a, TileKey b) { return mortonCode(a.row, a.col) < mortonCode(b.row, b.col); });
  return blocks;
}

Status makeShardPlan(const TilePlan& plan, int count, bool levelsOfDetail, ShardPlan* out) {
  const int64_t tiles = plan.tileCount();
  if (count < 1 || count > kMaxShards) return Status::badInput("--shard: N must be in 1.." + std::to_string(kMaxShards));
  if (count > tiles)
    return Status::badInput("--shard: " + std::to_string(count) + " shards, but the plan has only " +
                            std::to_string(tiles) + " tiles (at most one shard per tile)");
  int top = 0;
  while (ceilDiv(plan.Nw, int64_t{1} << top) > 1 || ceilDiv(plan.Nh, int64_t{1} << top) > 1) ++top;
  // A few block levels are enough: below about 64 blocks per shard the
  // balance is already within a few per cent and the halo only grows.
  std::optional<ShardPlan> best;
  double bestCost = 0;
  for (int m = top; m >= 0; --m) {
    const Blocks b = blocksAt(plan, m);
    if (b.w * b.h < count) continue;
    ShardPlan p;
    p.count = count;
    p.blockLevel = m;
    p.blockSize = b.size;
    p.blocksW = b.w;
    p.blocksH = b.h;
    p.lodTopLevel = top;
    p.blockShard = partitionBlocks(b, count);
    p.shardTiles.assign(static_cast<std::size_t>(count), 0);
    for (std::size_t i = 0; i < b.tiles.size(); ++i) p.shardTiles[static_cast<std::size_t>(p.blockShard[i])] += b.tiles[i];
    p.shardHalo = haloCounts(plan, b, p.blockShard, count);
    // A shard's own tile costs one leaf, plus with levels of detail its share
    // of the parents the shard builds (a third of a parent per leaf).
    const double ownTile = levelsOfDetail ? 1.0 + kParentCostInTiles / 3.0 : 1.0;
    double cost = 0;
    for (int s = 0; s < count; ++s)
      cost = std::max(cost, ownTile * static_cast<double>(p.shardTiles[static_cast<std::size_t>(s)]) +
                                static_cast<double>(p.shardHalo[static_cast<std::size_t>(s)]));
    if (levelsOfDetail) {
      // `landmesh finish` builds every parent above the blocks, after the shards.
      int64_t parents = 0;
      for (int level = m + 1; level <= top; ++level)
        parents += ceilDiv(plan.Nw, int64_t{1} << level) * ceilDiv(plan.Nh, int64_t{1} << level);
      cost += kParentCostInTiles * static_cast<double>(parents);
    }
    if (!best || cost < bestCost) best = std::move(p), bestCost = cost;
    if (b.w * b.h > 64 * static_cast<int64_t>(count)) break;
  }
  *out = std::move(*best);
  return Status::ok();
}

}  // namespace landmesh
