// --simplify-method paper (paper_simplify.hpp).
//
// References:
// - Liu et al. (the seed paper, section III.C): the quadric error metric
//   with the colours' change in the error; a careful segmentation of the
//   area first; only the vertex pairs of complex objects go to the heap;
//   big planar regions go through a bucket-sorted structure with a cheap
//   error that contracts more than one pair in one step.
// - M. Garland, P. S. Heckbert, "Surface Simplification Using Quadric Error
//   Metrics", SIGGRAPH 97, and "Simplifying Surfaces with Color and Texture
//   using Quadric Error Metrics", IEEE Visualization 98: the heap's cost.
#include "landmesh/simplify/paper_simplify.hpp"

#include <algorithm>
#include <limits>

#include "landmesh/core/thread_clock.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/simplify/collapse_cost.hpp"
#include "landmesh/simplify/collapse_heap.hpp"
#include "landmesh/simplify/planar_buckets.hpp"
#include "landmesh/simplify/stage_schedule.hpp"
#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh {

std::vector<PaperStage> planPaperStages(const SimplifyOptions& options) {
  std::vector<PaperStage> stages;
  if (options.ratio > 0) {
    for (double b = kRatioFirstBound; b < kRatioLastBound; b *= 2) stages.push_back({b, false});
    stages.push_back({std::numeric_limits<double>::infinity(), true});
  } else {
    stages.push_back({options.maxError, false});
  }
  return stages;
}

TileMesh simplifyPaper(const HeightGrid& grid, TileMesh gridMesh, const SimplifyOptions& options,
                       const PaperSetup& setup, SimplifyStats* stats) {
  SimplifyStats& st = *stats;
  double tick = threadCpuSeconds();
  auto lap = [&](double* into) {
    const double now = threadCpuSeconds();
    *into += now - tick;
    tick = now;
  };
  const GridFrame frame = GridFrame::of(grid);
  // The minimum triangle height of every method (simplify_tile.cpp).
  const double minHeight = 1e-4 * std::min(frame.dx, frame.dy);
  CollapseCost cost(gridMesh, setup.origin, setup.useColor, options.colorWeight);
  TileTopology topology(grid, std::move(gridMesh), setup.rules);
  // The segmentation: planar regions to the bucket queue, the rest (the
  // complex objects) to the heap.
  const std::vector<uint8_t> planar = segmentPlanarRegions(grid, topology.vertexCount(), &st.planarVertices);
  std::vector<uint8_t> complexObjects(planar.size());
  for (std::size_t v = 0; v < planar.size(); ++v) complexObjects[v] = !planar[v];
  const VerticalCheck check(grid);
  CollapseCheck collapseCheck(topology, check, minHeight);
  CollapseHeap heap(topology, cost, collapseCheck, options.cutLines, frame, &st);
  lap(&st.setupSeconds);

  auto targetReached = [&] { return topology.countedTriangles() <= setup.target; };
  for (const PaperStage& stage : planPaperStages(options)) {
    if (targetReached()) break;
    if (st.planarVertices > 0) bucketStage(topology, cost, collapseCheck, planar, stage.bound, setup.target, &st);
    lap(&st.bucketSeconds);
    if (targetReached()) break;
    // Every live triangle meets the stage's bound: the grid mesh's hold
    // only their corners' pixels, and each contraction so far was checked
    // at this bound or a smaller one.
    heap.run(stage.bound, setup.target, true, stage.heapFromAll ? nullptr : &complexObjects);
    lap(&st.heapSeconds);
  }
  std::vector<uint32_t> oldIndex;
  TileMesh out = topology.compact(&oldIndex);
  for (std::size_t i = 0; i < out.colors.size(); ++i) out.colors[i] = cost.color(oldIndex[i], out.colors[i]);
  st.pixelChecks += check.pixelChecks();
  st.witnessRejects += collapseCheck.witnessRejects();
  lap(&st.setupSeconds);
  return out;
}

}  // namespace landmesh
