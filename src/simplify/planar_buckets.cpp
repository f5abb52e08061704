#include "landmesh/simplify/planar_buckets.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "landmesh/simplify/collapse_heap.hpp"

namespace landmesh {

using enum VertexKind;

namespace {

constexpr int kBuckets = 256;

int bucketOf(double cost) {
  if (!(cost > 1e-30)) return 0;
  int e = 0;
  const double m = std::frexp(cost, &e);  // cost = m 2^e, m in [0.5, 1)
  const int b = 2 * (e + 100) + (m >= 0.7071 ? 1 : 0);
  return std::clamp(b, 1, kBuckets - 1);
}

// Removal targets of u, cheapest first.
void bestTargets(TileTopology& topology, const CollapseCost& cost, uint32_t u, std::vector<uint32_t>& ring,
                 std::vector<std::pair<double, uint32_t>>& out) {
  out.clear();
  topology.ringOf(u, ring);
  for (uint32_t v : ring) {
    if (!topology.mayRemoveOnto(u, v, topology.kind(u) == kFree ? 2 : topology.sharedTriangles(u, v))) continue;
    const CollapsePlan p{u, v, topology.position(v), 0};
    out.push_back({cost.of(p), v});
  }
  std::sort(out.begin(), out.end());
}

}  // namespace

// Region growing on the pixel grid.
std::vector<uint8_t> segmentPlanarRegions(const HeightGrid& grid, std::size_t vertexCount, int64_t* planarVertices) {
  std::vector<uint8_t> planar(vertexCount, 0);
  const int w = grid.width, h = grid.height;
  const std::size_t valid = std::count_if(grid.z.begin(), grid.z.end(), [](float z) { return !std::isnan(z); });
  if (valid != vertexCount) return planar;  // not the grid mesh of this grid: everything is complex
  std::vector<uint32_t> vertexOf(grid.z.size(), kNoIndex);
  uint32_t next = 0;
  for (std::size_t k = 0; k < grid.z.size(); ++k)
    if (!std::isnan(grid.z[k])) vertexOf[k] = next++;
  std::vector<uint8_t> flat(grid.z.size(), 0);
  auto z = [&](int i, int j) { return grid.z[grid.index(i, j)]; };
  auto secondOk = [&](int i, int j, int di, int dj) {
    const int i0 = i - di, j0 = j - dj, i1 = i + di, j1 = j + dj;
    if (i0 < 0 || j0 < 0 || i1 >= w || j1 >= h || i1 < 0 || j1 < 0 || i0 >= w || j0 >= h) return true;
    const float a = z(i0, j0), b = z(i1, j1);
    if (std::isnan(a) || std::isnan(b)) return false;
    return std::fabs(double(a) + double(b) - 2.0 * z(i, j)) <= kPlanarTolerance;
  };
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      if (!std::isnan(z(i, j)) && secondOk(i, j, 1, 0) && secondOk(i, j, 0, 1) && secondOk(i, j, 1, 1) &&
          secondOk(i, j, 1, -1))
        flat[grid.index(i, j)] = 1;
  std::vector<uint32_t> queue;
  std::vector<uint8_t> seen(grid.z.size(), 0);
  for (std::size_t s = 0; s < flat.size(); ++s) {
    if (!flat[s] || seen[s]) continue;
    queue.clear();
    queue.push_back(static_cast<uint32_t>(s));
    seen[s] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int i = static_cast<int>(queue[q] % w), j = static_cast<int>(queue[q] / w);
      const int ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
      for (int d = 0; d < 4; ++d) {
        if (ni[d] < 0 || nj[d] < 0 || ni[d] >= w || nj[d] >= h) continue;
        const std::size_t k = grid.index(ni[d], nj[d]);
        if (flat[k] && !seen[k]) {
          seen[k] = 1;
          queue.push_back(static_cast<uint32_t>(k));
        }
      }
    }
    if (static_cast<int64_t>(queue.size()) < kMinPlanarRegion) continue;
    for (uint32_t k : queue) planar[vertexOf[k]] = 1;
    *planarVertices += static_cast<int64_t>(queue.size());
  }
  return planar;
}

void bucketStage(TileTopology& topology, CollapseCost& cost, CollapseCheck& check, const std::vector<uint8_t>& planar,
                 double bound, int64_t target, SimplifyStats* stats) {
  std::vector<std::vector<uint32_t>> buckets(kBuckets);
  const uint32_t n = static_cast<uint32_t>(topology.vertexCount());
  std::vector<uint8_t> queued(n, 0);
  std::vector<uint32_t> ring, ringU;
  std::vector<std::pair<double, uint32_t>> targets;
  auto enqueue = [&](uint32_t u, int* cursor) {
    if (queued[u] || !planar[u] || topology.kind(u) == kLocked || topology.kind(u) == kDead) return;
    bestTargets(topology, cost, u, ring, targets);
    if (targets.empty()) return;
    const int b = bucketOf(targets.front().first);
    buckets[b].push_back(u);
    queued[u] = 1;
    if (cursor && b < *cursor) *cursor = b;
  };
  auto targetReached = [&] { return topology.countedTriangles() <= target; };
  for (uint32_t u = 0; u < n; ++u) enqueue(u, nullptr);
  ++stats->bucketPasses;
  int cursor = 0, drained = -1;
  while (cursor < kBuckets && !targetReached()) {
    if (buckets[cursor].empty()) {
      ++cursor;
      continue;
    }
    if (cursor != drained) {  // a new step: this bucket's pairs, in no order
      drained = cursor;
      ++stats->bucketSteps;
    }
    const uint32_t u = buckets[cursor].back();
    buckets[cursor].pop_back();
    queued[u] = 0;
    if (topology.kind(u) == kDead) continue;
    bestTargets(topology, cost, u, ring, targets);
    if (targets.empty()) continue;
    const int b = bucketOf(targets.front().first);
    if (b > cursor) {
      buckets[b].push_back(u);
      queued[u] = 1;
      continue;
    }
    topology.ringOf(u, ringU);
    for (std::size_t t = 0; t < targets.size() && t < 3; ++t) {
      const uint32_t v = targets[t].second;
      const CollapsePlan p{u, v, topology.position(v), targets[t].first};
      if (!topology.linkConditionHolds(u, v) || !check.staysValid(p)) continue;
      if (!check.within(p, bound)) {
        ++stats->rejectedByError;
        continue;
      }
      applyCollapse(topology, cost, p);
      ++stats->bucketCollapses;
      for (uint32_t w : ringU) {
        if (queued[w]) continue;  // re-evaluated when popped
        enqueue(w, &cursor);
      }
      break;
    }
  }
}

}  // namespace landmesh
