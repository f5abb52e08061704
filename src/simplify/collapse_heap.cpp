#include "landmesh/simplify/collapse_heap.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "landmesh/simplify/bucketed_heap.hpp"

namespace landmesh {

using enum VertexKind;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The cost rounded to float (ties then go by edge), as an integer whose
// order is the floats' order: negative floats reversed, -0 taken as +0
// (which float comparison holds equal). Costs are never NaN: only finite
// ones are pushed.
uint32_t costKey(double cost) {
  uint32_t u;
  const float c = float(cost) + 0.0f;  // -0 -> +0
  std::memcpy(&u, &c, sizeof u);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

// 16 bytes, so that a node's four children span one cache line, laid out so
// that the entry read as one little-endian 128-bit integer is its pop
// order: cheapest first, ties by edge (deterministic), then by stamp (two
// entries of one edge at one cost: at most one is fresh, and which pops
// first changes nothing). `stamp` is version(a) + version(b) when
// evaluated: versions only grow, so an equal sum means both are unchanged.
struct HeapEntry {
  uint32_t stamp;
  uint32_t b, a;  // the edge, a < b
  uint32_t cost;  // costKey
  static HeapEntry of(double c, uint32_t a, uint32_t b, uint32_t stamp) { return {stamp, b, a, costKey(c)}; }
  unsigned __int128 key() const {
    unsigned __int128 k;
    std::memcpy(&k, this, sizeof k);
    return k;
  }
};
static_assert(sizeof(HeapEntry) == 16 && std::endian::native == std::endian::little);

// Bins of an eighth of an octave of cost (the top 12 bits of its key).
constexpr uint32_t kHeapBins = 4096;
uint32_t heapBinOf(const HeapEntry& e) { return e.cost >> 20; }
using EdgeQueue = BucketedHeap<HeapEntry, &heapBinOf, kHeapBins>;

}  // namespace

void applyCollapse(TileTopology& topology, CollapseCost& cost, const CollapsePlan& p) {
  topology.collapse(p);
  cost.merge(p.kept, p.removed);
}

CollapseHeap::CollapseHeap(TileTopology& topology, CollapseCost& cost, CollapseCheck& check, const Rect& cutLines,
                           const GridFrame& frame, SimplifyStats* stats)
    : topology_(topology),
      cost_(cost),
      check_(check),
      cutLines_(cutLines),
      snapX_(kCutLineSnapPixels * frame.dx),
      snapY_(kCutLineSnapPixels * frame.dy),
      frame_(frame),
      stats_(stats) {}

Vec3 CollapseHeap::ontoCutLines(Vec3 p) const {
  for (double line : {cutLines_.xmin, cutLines_.xmax})
    if (std::fabs(p.x - line) < snapX_) p.x = line;
  for (double line : {cutLines_.ymin, cutLines_.ymax})
    if (std::fabs(p.y - line) < snapY_) p.y = line;
  return p;
}

int CollapseHeap::candidates(uint32_t a, uint32_t b, const CollapseCost::Edge& ec, int shared, Candidate* out) const {
  int n = 0;
  const Vec3& pa = topology_.position(a);
  const Vec3& pb = topology_.position(b);
  if (topology_.kind(a) == kFree && topology_.kind(b) == kFree) {
    const uint32_t k = std::min(a, b), r = std::max(a, b);
    Vec3 optimum;
    if (cost_.optimum(ec, &optimum)) out[n++] = {r, k, optimum, true};
    out[n++] = {r, k, pa, false};
    out[n++] = {r, k, pb, false};
    out[n++] = {r, k, {(pa.x + pb.x) / 2, (pa.y + pb.y) / 2, (pa.z + pb.z) / 2}, true};
  } else {
    if (topology_.mayRemoveOnto(a, b, shared)) out[n++] = {a, b, pb, false};
    if (topology_.mayRemoveOnto(b, a, shared)) out[n++] = {b, a, pa, false};
  }
  return n;
}

double CollapseHeap::estimate(uint32_t a, uint32_t b) {
  const bool bothFree = topology_.kind(a) == kFree && topology_.kind(b) == kFree;
  const CollapseCost::Edge ec = cost_.edge(a, b);
  // A sum of squared plane distances costs least at its minimiser: the
  // other placements need not be costed for the key (up to rounding; the
  // pop costs every placement again and re-queues on a different key).
  Vec3 optimum;
  if (bothFree && cost_.optimum(ec, &optimum)) return cost_.at(ec, optimum);
  const int shared = bothFree ? 0 : topology_.sharedTriangles(a, b);
  Candidate c[4];
  const int n = candidates(a, b, ec, shared, c);
  double best = kInf;
  for (int i = 0; i < n; ++i) best = std::min(best, cost_.at(ec, c[i].pos));
  return best;
}

int CollapseHeap::evaluate(uint32_t a, uint32_t b) {
  placementCount_ = 0;
  ++stats_->edgeEvaluations;
  const int shared = topology_.sharedTriangles(a, b);
  if (shared < 1) return -1;
  const CollapseCost::Edge ec = cost_.edge(a, b);
  Candidate c[4];
  const int n = candidates(a, b, ec, shared, c);
  for (int j = 0; j < n; ++j) {
    const Vec3 pos = c[j].offLattice ? ontoCutLines(c[j].pos) : c[j].pos;
    const CollapsePlan p{c[j].removed, c[j].kept, pos, cost_.at(ec, pos)};
    int i = placementCount_++;  // insertion: stable, cheapest first
    for (; i > 0 && p.cost < placements_[i - 1].cost; --i) placements_[i] = placements_[i - 1];
    placements_[i] = p;
  }
  valid_.fill(-1);
  for (int i = 0; i < placementCount_; ++i)
    if (placementValid(i)) return i;
  return -1;
}

bool CollapseHeap::placementValid(int i) {
  if (valid_[i] < 0) valid_[i] = check_.staysValid(placements_[i]) ? 1 : 0;
  return valid_[i] == 1;
}

void CollapseHeap::run(double bound, int64_t target, bool liveWithinBound, const std::vector<uint8_t>* onlyAround,
                       double stopShare) {
  std::vector<HeapEntry> entries;
  const uint32_t n = static_cast<uint32_t>(topology_.vertexCount());
  for (uint32_t a = 0; a < n; ++a) {
    if (topology_.kind(a) == kDead || topology_.trianglesOf(a).empty()) continue;
    topology_.ringOf(a, ring_);
    for (uint32_t b : ring_) {
      if (b < a || (topology_.kind(a) == kLocked && topology_.kind(b) == kLocked)) continue;
      if (onlyAround && !(*onlyAround)[a] && !(*onlyAround)[b]) continue;
      const double c = estimate(a, b);
      if (c < kInf) entries.push_back(HeapEntry::of(c, a, b, topology_.version(a) + topology_.version(b)));
    }
  }
  auto stale = [&](const HeapEntry& e) {  // (one branch on the answer, not one per test)
    return (topology_.kind(e.a) == kDead) | (topology_.kind(e.b) == kDead) |
           (topology_.version(e.a) + topology_.version(e.b) != e.stamp);
  };
  auto targetReached = [&] { return topology_.countedTriangles() <= target; };
  EdgeQueue heap;
  heap.assign(std::move(entries));
  check_.setUnchangedWithinBound(liveWithinBound);
  std::size_t purgeAt = 2 * heap.size() + 4096;
  // The stop share's regions (see kHeapStopRegion): evaluations and
  // collapses in the current window of each, and whether it closed.
  struct StopRegion {
    int32_t evaluations = 0, collapses = 0;
    bool closed = false;
  };
  const int regionsAcross = (std::max(frame_.width, 1) + kHeapStopRegion - 1) / kHeapStopRegion;
  const int regionsDown = (std::max(frame_.height, 1) + kHeapStopRegion - 1) / kHeapStopRegion;
  std::vector<StopRegion> regions(stopShare > 0 ? std::size_t(regionsAcross) * std::size_t(regionsDown) : 0);
  auto regionOf = [&](uint32_t a, uint32_t b) -> StopRegion& {
    const Vec3 &pa = topology_.position(a), &pb = topology_.position(b);
    const double col = (0.5 * (pa.x + pb.x) - frame_.x0) * frame_.invDx;
    const double row = (frame_.y0 - 0.5 * (pa.y + pb.y)) * frame_.invDy;
    const int i = std::clamp(int(col + 0.5) / kHeapStopRegion, 0, regionsAcross - 1);
    const int j = std::clamp(int(row + 0.5) / kHeapStopRegion, 0, regionsDown - 1);
    return regions[std::size_t(j) * std::size_t(regionsAcross) + std::size_t(i)];
  };
  while (!heap.empty() && !targetReached()) {
    if (heap.size() > purgeAt) {  // mostly stale entries: drop them
      heap.purge(stale);
      purgeAt = 2 * heap.size() + 4096;
    }
    const HeapEntry e = heap.top();
    heap.pop();
    if (stale(e)) continue;
    StopRegion* region = regions.empty() ? nullptr : &regionOf(e.a, e.b);
    if (region) {
      if (region->closed) continue;
      if (region->evaluations == kHeapStopWindow) {
        if (double(region->collapses) < stopShare * double(kHeapStopWindow)) {
          region->closed = true;
          continue;
        }
        region->evaluations = region->collapses = 0;
      }
      ++region->evaluations;
    }
    const int first = evaluate(e.a, e.b);
    if (first < 0) continue;
    const CollapsePlan& p = placements_[first];
    if (costKey(p.cost) != e.cost) {  // an estimate, or the neighbourhood changed since the evaluation
      if (topology_.linkConditionHolds(e.a, e.b)) heap.push(HeapEntry::of(p.cost, e.a, e.b, e.stamp));
      continue;
    }
    // The valid placements in cost order, the first within the bound
    // collapses. The link condition (which no placement changes) once,
    // after the cheap witness rejects and before the first full scan: the
    // same decisions as testing it first.
    const CollapsePlan* chosen = nullptr;
    bool linkTested = false, unlinked = false;
    for (int i = first; i < placementCount_ && !chosen && !unlinked; ++i) {
      if (!placementValid(i)) continue;
      const CollapsePlan& q = placements_[i];
      if (check_.refusedByWitness(q, bound)) continue;
      if (!linkTested) {
        linkTested = true;
        unlinked = !topology_.linkConditionHolds(e.a, e.b);
        if (unlinked) break;
      }
      if (check_.pixelsWithin(q, bound)) chosen = &q;
    }
    if (!chosen) {
      if (!unlinked) ++stats_->rejectedByError;
      continue;
    }
    const CollapsePlan q = *chosen;
    applyCollapse(topology_, cost_, q);
    if (region) ++region->collapses;
    ++stats_->heapCollapses;
    stats_->placementFallbacks += chosen != &placements_[first];
    topology_.ringOf(q.kept, ring_);
    for (uint32_t w : ring_) {
      if (topology_.kind(w) == kLocked && topology_.kind(q.kept) == kLocked) continue;
      const uint32_t a = std::min(w, q.kept), b = std::max(w, q.kept);
      const double c = estimate(a, b);
      if (c < kInf) heap.push(HeapEntry::of(c, a, b, topology_.version(a) + topology_.version(b)));
    }
  }
  check_.setUnchangedWithinBound(false);
}

}  // namespace landmesh
