// The exact collapse heap of step 3 (Garland & Heckbert 1997): every
// remaining edge keyed by the cost of its cheapest placement
// (collapse_cost.hpp), popped cheapest first; a popped edge collapses at
// the cheapest of its placements that keeps the mesh valid and meets the
// vertical bound exactly (vertical_check.hpp), and the edges around the
// kept vertex are keyed again.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/simplify/collapse_cost.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/simplify/tile_topology.hpp"
#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh {

// A placement off the pixel lattice (the quadric's optimum, a midpoint)
// closer than this many pixels to a cut line (SimplifyOptions::cutLines),
// across it, is moved onto it: a vertex a few micrometres beside a cut line
// would give a cluster of seam points nanometres apart and, once the
// neighbour's points are stitched in, slivers.
inline constexpr double kCutLineSnapPixels = 0.01;

// A heap run's stop share is measured region by region: squares of this
// many pixels of the window, each over its own last kHeapStopWindow edge
// evaluations (an edge belongs to the region of its midpoint). A region
// whose share falls below closes, and the run goes on elsewhere, so what a
// region keeps does not depend on how far the rest of the window got (a
// change of the heights in one place leaves the others' collapses as they
// were, see --update).
inline constexpr int kHeapStopRegion = 64;
inline constexpr int64_t kHeapStopWindow = 256;

// Collapses p in the topology and merges the cost of p.removed into p.kept.
void applyCollapse(TileTopology& topology, CollapseCost& cost, const CollapsePlan& p);

class CollapseHeap {
 public:
  // cutLines: SimplifyOptions::cutLines. stats (not null) receives the
  // heap's counters (heapCollapses, rejectedByError, edgeEvaluations,
  // placementFallbacks).
  CollapseHeap(TileTopology& topology, CollapseCost& cost, CollapseCheck& check, const Rect& cutLines,
               const GridFrame& frame, SimplifyStats* stats);

  // One stage: collapses until no edge passes the bound (metres; infinity:
  // none) or topology.countedTriangles() <= target. liveWithinBound: every
  // live triangle already meets the bound (the bulk stage's, say), so that
  // the triangles a plan leaves unchanged are not checked again. With
  // onlyAround, the heap starts from the edges with an endpoint marked there
  // (elsewhere nothing changed since the last stage at this bound, so every
  // collapse there would be refused again). With stopShare > 0 the run
  // also stops collapsing in a region (kHeapStopRegion) once fewer than
  // stopShare of that region's last kHeapStopWindow edge evaluations
  // collapsed.
  void run(double bound, int64_t target, bool liveWithinBound, const std::vector<uint8_t>* onlyAround = nullptr,
           double stopShare = 0);

 private:
  // The placements an edge may collapse at, in a fixed order: for two free
  // vertices (removing the higher index onto the lower) the quadric's
  // optimum when regular, either endpoint and the midpoint; otherwise the
  // half-edge collapses the border rules allow. offLattice: a computed
  // position (optimum, midpoint), snapped onto cut lines when evaluated.
  struct Candidate {
    uint32_t removed, kept;
    Vec3 pos;
    bool offLattice;
  };
  int candidates(uint32_t a, uint32_t b, const CollapseCost::Edge& ec, int shared, Candidate* out) const;
  // A lower bound of the cheapest valid placement's cost, without the
  // validity tests: the
  // cheapest candidate, valid or not, before snapping (infinity when the
  // border rules allow none). An edge whose cheapest placement turns out
  // invalid when popped goes back with its exact cost, so the pop order is
  // the one of exact costs.
  double estimate(uint32_t a, uint32_t b);
  // The placements of edge (a, b) in cost order (ties in candidate order)
  // into placements_; returns the index of the cheapest valid one (no
  // flip, no sliver; -1: none). Validity is tested in that order as far as
  // needed (placementValid): when the cheapest valid placement fails the
  // vertical bound the heap tries the next valid one (the optimal position
  // often lands a vertex off a wall that an endpoint keeps). The link
  // condition is the caller's to test (no placement depends on it).
  int evaluate(uint32_t a, uint32_t b);
  bool placementValid(int i);
  Vec3 ontoCutLines(Vec3 p) const;

  TileTopology& topology_;
  CollapseCost& cost_;
  CollapseCheck& check_;
  Rect cutLines_;
  double snapX_, snapY_;  // metres
  GridFrame frame_;
  SimplifyStats* stats_;
  std::array<CollapsePlan, 4> placements_;
  std::array<int8_t, 4> valid_;  // per placement: -1 not tested yet, 0, 1
  int placementCount_ = 0;
  std::vector<uint32_t> ring_;
};

}  // namespace landmesh
