// Step 3 of the method: the driver that runs the stages of
// stage_schedule.hpp over a tile window.
//
// References:
// - M. Garland, P. S. Heckbert, "Surface Simplification Using Quadric Error
//   Metrics", SIGGRAPH 97: per-vertex quadrics from the adjacent planes,
//   optimal contraction by the 3x3 system, a heap of candidate pairs.
// - M. Garland, P. S. Heckbert, "Simplifying Surfaces with Color and Texture
//   using Quadric Error Metrics", IEEE Visualization 98, and H. Hoppe, "New
//   Quadric Metric for Simplifying Meshes with Appearance Attributes", IEEE
//   Visualization 99: colour joins the error (collapse_cost.hpp).
// - Liu et al. (the seed paper, section III.C): segment the tile first;
//   vertex pairs of complex objects go to the exact heap, big planar regions
//   to a bucket-sorted queue that contracts many pairs per pass. Here the
//   bulk stage (greedy insertion, or the RTIN where the centres are
//   unevenly spaced) does that work from the coarse end before the heap;
//   the bucket queue runs where qem has no bulk stage (planar_buckets.hpp),
//   and the paper's own pipeline is kPaper (paper_simplify.hpp).
//
// What is added for a 2.5D tile mesh: every collapse is checked exactly
// against the DSM pixels under the changed triangles (the vertical maxError
// guarantee) and against flips and triangles thinner than 1e-4 pixel seen
// from above; border and hole-outline vertices only move where the covered
// pixel centres stay the same (tile_topology.hpp).
#include "landmesh/simplify/simplify_tile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "landmesh/core/thread_clock.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/collapse_cost.hpp"
#include "landmesh/simplify/collapse_heap.hpp"
#include "landmesh/simplify/edge_flips.hpp"
#include "landmesh/simplify/greedy_insertion.hpp"
#include "landmesh/simplify/height_refit.hpp"
#include "landmesh/simplify/paper_simplify.hpp"
#include "landmesh/simplify/planar_buckets.hpp"
#include "landmesh/simplify/rtin_predecimate.hpp"
#include "landmesh/simplify/stage_schedule.hpp"
#include "landmesh/simplify/tile_topology.hpp"
#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh {
namespace {

// Thread CPU seconds, added to the phase a lap closes.
class PhaseClock {
 public:
  void lap(double* into) {
    const double now = threadCpuSeconds();
    *into += now - tick_;
    tick_ = now;
  }

 private:
  double tick_ = threadCpuSeconds();
};

// What the window is simplified from, and the target in ratio mode.
struct Start {
  TileMesh mesh;
  bool fromGrid = false;  // mesh is not (yet) built: the bulk stage reads the grid mesh from the grid
  Vec3 origin;            // the cost's local origin
  bool useColor = false;
  bool countInRegion = false;
  int64_t trianglesInRegion = 0;  // the grid triangles the ratio target is a share of
  int64_t target = 0;             // ratio mode: the count to reach (0 in error mode)
};

// kGreedy: greedy insertion alone, to the bound (error mode) or to the
// triangle target (ratio mode, down to rounding). False where it cannot
// run (see greedyInsertionMesh).
bool greedyOnly(const HeightGrid& grid, const Start& s, const SimplifyOptions& opt, const SimplifyStats& st,
                TileMesh* out) {
  if (!opt.bordersSlide) return false;  // it keeps only the border vertices it inserts
  GreedyInsertionOptions gio;
  if (opt.ratio > 0) {
    gio.bound = kGreedyRatioFloor;
    // The target counts what the region keeps; greedy insertion counts the
    // whole window's triangles (about evenly dense): scaled by the region's
    // share of the grid's triangles, plus the pieces of the triangles the
    // cut splits, a tile ends near the target.
    double share = 1.0;
    if (s.countInRegion && st.trianglesIn > 0)
      share = std::min(1.0, double(s.trianglesInRegion) / double(st.trianglesIn));
    gio.maxTriangles = std::max<int64_t>(std::llround(share * double(s.target)), 1);
  } else {
    gio.bound = opt.maxError;
  }
  gio.stepTolerance = greedyStepTolerance(opt.ratio > 0 ? kRatioBulkBound : opt.maxError);
  gio.startBlock = kBulkStartBlock;
  return s.fromGrid ? greedyInsertionFromGrid(grid, out, gio) : greedyInsertionMesh(grid, s.mesh, out, gio);
}

// The bulk stage: replaces s.mesh by the coarse mesh when it has at least
// the target's triangles (returns its bound, else 0); builds the grid mesh
// when the heap must start from it.
double bulkStage(const HeightGrid& grid, const BulkStagePlan& plan, Start& s, SimplifyStats& st) {
  double meshBound = 0;
  if (plan.run) {
    PredecimateOptions po;
    po.bound = plan.bound;
    po.colorTolerance = plan.colorTolerance;
    GreedyInsertionOptions gio;
    gio.bound = plan.bound;
    gio.minTriangles = s.target;
    gio.stepTolerance = plan.stepTolerance;
    gio.startBlock = kBulkStartBlock;
    // Greedy insertion where the lattice is even (always at sampling 1), the
    // RTIN where it is not (a clipped last block when sampling).
    TileMesh coarse;
    bool made = false;
    if (plan.bound > 0) {
      made = s.fromGrid ? greedyInsertionFromGrid(grid, &coarse, gio) : greedyInsertionMesh(grid, s.mesh, &coarse, gio);
      if (!made)
        made = s.fromGrid ? predecimateGrid(grid, &coarse, po) : predecimateGridMesh(grid, s.mesh, &coarse, po);
    }
    if (made && static_cast<int64_t>(coarse.triangles.size()) >= s.target) {
      s.mesh = std::move(coarse);
      s.fromGrid = false;
      meshBound = plan.bound;
      st.trianglesAfterPredecimation = static_cast<int64_t>(s.mesh.triangles.size());
    }
  }
  if (s.fromGrid) {
    s.mesh = buildGridMesh(grid);
    s.fromGrid = false;
  }
  return meshBound;
}

TopologyRules topologyRules(const SimplifyOptions& opt, const Start& s) {
  TopologyRules rules;
  rules.bordersSlide = opt.bordersSlide;
  rules.cutHoleCorners = opt.cutHoleCorners;
  rules.cutHoleCornersInside = opt.cutHoleCornersInside;
  rules.countInRegion = s.countInRegion;
  rules.region = opt.ratioRegion;
  return rules;
}

// The heap stages, flips and refit of `schedule` on the mesh of s.
TileMesh runStages(const HeightGrid& grid, Start& s, const SimplifyOptions& opt, double meshBound,
                   SimplifyStats& st, PhaseClock& clock) {
  const GridFrame frame = GridFrame::of(grid);
  // 1e-4 pixel: a triangle keeps its orientation when written with 1 um
  // precision (OBJ, VRML text), and never becomes a sliver in a viewer.
  const double minHeight = 1e-4 * std::min(frame.dx, frame.dy);
  CollapseCost cost(s.mesh, s.origin, s.useColor, opt.colorWeight);
  TileTopology topology(grid, std::move(s.mesh), topologyRules(opt, s));
  const std::vector<uint8_t> planar = opt.method == SimplifyMethod::kImproved
                                          ? segmentPlanarRegions(grid, topology.vertexCount(), &st.planarVertices)
                                          : std::vector<uint8_t>(topology.vertexCount(), 0);
  const VerticalCheck check(grid);
  CollapseCheck collapseCheck(topology, check, minHeight);
  CollapseHeap heap(topology, cost, collapseCheck, opt.cutLines, frame, &st);
  EdgeFlips flips(topology, check, minHeight);
  clock.lap(&st.setupSeconds);

  const StageSchedule schedule = planHeapStages(opt, meshBound);
  const double liveBound = meshBound > 0 ? meshBound : SimplifyOptions::kUnbounded;
  auto targetReached = [&] { return topology.countedTriangles() <= s.target; };
  for (const HeapStage& stage : schedule.stages) {
    if (targetReached()) break;
    if (stage.bucketQueue && st.planarVertices > 0)
      bucketStage(topology, cost, collapseCheck, planar, stage.bound, s.target, &st);
    clock.lap(&st.bucketSeconds);
    if (targetReached()) break;
    heap.run(stage.bound, s.target, stage.bound >= liveBound, nullptr, stage.stopShare);
    clock.lap(&st.heapSeconds);
    // Flips, then the heap again on the retriangulated mesh, while flips
    // make collapses possible.
    for (int round = 0; round < stage.flipRounds && !targetReached(); ++round) {
      const int64_t before = topology.aliveTriangles();
      flips.clearFlipped();
      int64_t flipped = 0;
      for (int k = 0; k < schedule.flipPassesPerRound; ++k) {
        const int64_t f = flips.pass();
        flipped += f;
        if (f == 0) break;
      }
      st.edgeFlips += flipped;
      clock.lap(&st.flipSeconds);
      if (flipped == 0) break;
      heap.run(stage.bound, s.target, stage.bound >= liveBound, &flips.flippedVertices(), stage.stopShare);
      clock.lap(&st.heapSeconds);
      // Another round only while they pay: each one re-tries the collapses
      // around every flipped edge.
      if (double(before - topology.aliveTriangles()) < schedule.flipMinGain * double(before)) break;
    }
  }
  if (schedule.refitPasses > 0)
    refitHeights(topology, RefitRules{opt.refitBorderHeights, opt.bordersSlide}, schedule.refitPasses,
                 schedule.refitGrowth, schedule.refitLimit);
  std::vector<uint32_t> oldIndex;
  TileMesh out = topology.compact(&oldIndex);
  for (std::size_t i = 0; i < out.colors.size(); ++i) out.colors[i] = cost.color(oldIndex[i], out.colors[i]);
  st.pixelChecks = check.pixelChecks();
  st.witnessRejects = collapseCheck.witnessRejects();
  return out;
}

TileMesh simplify(const HeightGrid& grid, std::optional<TileMesh> given, SimplifyOptions opt, SimplifyStats* stats) {
  SimplifyStats st;
  if (opt.method == SimplifyMethod::kPaper && !opt.bordersSlide) opt.method = SimplifyMethod::kImproved;
  Start s;
  s.fromGrid = !given;
  if (given) s.mesh = std::move(*given);
  const bool bulk = planBulkStage(opt, grid.width, grid.height, false).run;
  // From the grid: the grid mesh's triangle count and its first triangle's
  // first height, without the mesh.
  int64_t gridTriangles = 0;
  double firstZ = 0;
  if (s.fromGrid && bulk && grid.width >= 3 && grid.height >= 3) {
    std::size_t firstPixel = 0;
    gridTriangles = gridTriangleCount(grid, &firstPixel);
    if (gridTriangles > 0) firstZ = double(grid.z[firstPixel]);
  }
  if (s.fromGrid && gridTriangles == 0) {
    s.mesh = buildGridMesh(grid);
    s.fromGrid = false;
  }
  st.trianglesIn = s.fromGrid ? gridTriangles : static_cast<int64_t>(s.mesh.triangles.size());
  if (!s.fromGrid && (s.mesh.triangles.empty() || grid.width < 2 || grid.height < 2)) {
    st.trianglesOut = st.trianglesIn;
    if (stats) *stats = st;
    return std::move(s.mesh);
  }
  s.origin = {grid.xs.front(), grid.ys.back(), s.fromGrid ? firstZ : s.mesh.positions[s.mesh.triangles[0].v[0]].z};
  s.useColor = (s.fromGrid ? grid.hasColors() : s.mesh.hasColors()) && opt.colorWeight > 0 &&
               opt.method != SimplifyMethod::kPlainHeap;  // kGreedy: for its fallback to kImproved
  const Rect& region = opt.ratioRegion;
  s.countInRegion = opt.ratio > 0 && (std::isfinite(region.xmin) || std::isfinite(region.xmax) ||
                                      std::isfinite(region.ymin) || std::isfinite(region.ymax));
  s.trianglesInRegion = st.trianglesIn;
  if (s.countInRegion) {  // the pipeline's count of a tile's grid triangles
    if (s.fromGrid) {
      s.trianglesInRegion = gridTrianglesInCore(grid, region);
    } else {
      s.trianglesInRegion = 0;
      for (const Tri& t : s.mesh.triangles) {
        const Vec3 &a = s.mesh.positions[t.v[0]], &b = s.mesh.positions[t.v[1]], &c = s.mesh.positions[t.v[2]];
        s.trianglesInRegion += inCoreHalfOpen(region, (a.x + b.x + c.x) / 3.0, (a.y + b.y + c.y) / 3.0);
      }
    }
  }
  s.target = opt.ratio <= 0            ? 0
             : opt.budgetTriangles > 0 ? opt.budgetTriangles
                                       : static_cast<int64_t>(std::llround(opt.ratio * s.trianglesInRegion));
  PhaseClock clock;
  if (opt.method == SimplifyMethod::kGreedy) {
    TileMesh out;
    if (greedyOnly(grid, s, opt, st, &out)) {
      clock.lap(&st.predecimateSeconds);
      st.trianglesAfterPredecimation = st.trianglesOut = static_cast<int64_t>(out.triangles.size());
      if (stats) *stats = st;
      return out;
    }
    opt.method = SimplifyMethod::kImproved;  // a window greedy insertion cannot take
  }
  if (opt.method == SimplifyMethod::kPaper) {  // the grid mesh is built: no bulk stage
    PaperSetup ps;
    ps.origin = s.origin;
    ps.useColor = s.useColor;
    ps.rules = topologyRules(opt, s);
    ps.target = s.target;
    TileMesh out = simplifyPaper(grid, std::move(s.mesh), opt, ps, &st);
    st.trianglesOut = static_cast<int64_t>(out.triangles.size());
    if (stats) *stats = st;
    return out;
  }
  const double meshBound = bulkStage(grid, planBulkStage(opt, grid.width, grid.height, s.useColor), s, st);
  clock.lap(&st.predecimateSeconds);
  TileMesh out = runStages(grid, s, opt, meshBound, st, clock);
  clock.lap(&st.setupSeconds);
  st.trianglesOut = static_cast<int64_t>(out.triangles.size());
  if (stats) *stats = st;
  return out;
}

}  // namespace

TileMesh simplifyTile(const HeightGrid& grid, TileMesh gridMesh, const SimplifyOptions& options,
                      SimplifyStats* stats) {
  return simplify(grid, std::move(gridMesh), options, stats);
}

TileMesh simplifyGrid(const HeightGrid& grid, const SimplifyOptions& options, SimplifyStats* stats) {
  return simplify(grid, std::nullopt, options, stats);
}

}  // namespace landmesh
