#include "landmesh/pipeline/ratio_pass.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <atomic>
#include <cmath>
#include <memory>

#include "landmesh/core/thread_clock.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/pipeline/tiles_to_compute.hpp"

namespace landmesh {

namespace {

// The curves of the tiles `indices` (in that order, which is the run's read
// order, so that the windows of a band share its decoded blocks), each to
// `limits`, in parallel; the grid triangles of their cores; the threads'
// CPU seconds added to *cpu.
void measureCurves(const RunContext& ctx, const std::vector<int64_t>& indices, const CurveLimits& limits,
                   std::vector<TileErrorCurve>& curves, std::vector<int64_t>& gridTriangles, double* cpu) {
  const double ratio = ctx.config.simplifyOptions.ratio;
  std::atomic<std::size_t> next{0};
  std::atomic<int64_t> cpuMicros{0};
  const int workers = oneapi::tbb::this_task_arena::max_concurrency();
  oneapi::tbb::parallel_for(0, workers, [&](int) {
    const double start = threadCpuSeconds();
    std::unique_ptr<TileReader> reader;
    const ReadPattern pattern{ctx.plan.C0 * ctx.frame.s, ctx.streamsByColumns()};
    if (TileReader::open(ctx.dsm, nullptr, ctx.frame, &reader, pattern).isOk()) {
      for (std::size_t i; (i = next.fetch_add(1)) < indices.size();) {
        if (ctx.config.stop && ctx.config.stop->load() != 0) break;
        const auto index = static_cast<std::size_t>(indices[i]);
        DenseTile tile;
        tile.result.key = ctx.plan.keyOf(indices[i]);
        try {
          readStage(ctx, *reader, tile);
          if (!tile.result.status.isOk()) continue;  // the run fails the tile, naming it
          const Rect core = ctx.coreGround(tile.result.key);
          gridTriangles[index] = gridTrianglesInCore(tile.grid, core);
          curves[index] = measureErrorCurve(tile.grid, core, ratio, limits);
        } catch (const std::exception&) {  // likewise
          curves[index] = TileErrorCurve();
        }
      }
    }
    cpuMicros += static_cast<int64_t>(1e6 * (threadCpuSeconds() - start));
  });
  *cpu += double(cpuMicros.load()) * 1e-6;
}

}  // namespace

bool sharesRatioBudget(const RunConfig& config) {
  return config.simplify && config.simplifyOptions.ratio > 0 && config.simplifyOptions.method == SimplifyMethod::kImproved;
}

void shareRatioBudget(RunContext* run) {
  const RunContext& ctx = *run;
  const int64_t n = ctx.plan.tileCount();
  std::vector<TileErrorCurve> curves(static_cast<std::size_t>(n));
  std::vector<int64_t> gridTriangles(static_cast<std::size_t>(n), 0);
  double cpu = 0;
  const std::vector<int64_t> order = tilesToCompute(ctx.plan, {}, false, ctx.streamsByColumns());
  measureCurves(ctx, order, {kRatioFirstCap, 0.0}, curves, gridTriangles, &cpu);
  int64_t all = 0;
  for (int64_t t : gridTriangles) all += t;
  const auto budget = static_cast<int64_t>(std::llround(ctx.config.simplifyOptions.ratio * double(all)));
  RatioAllocation first = allocateRatioBudget(curves, budget);
  // The tiles whose first curve stopped at its cap above that bound: their
  // counts there were too low, so the bound too; measured again down to it.
  std::vector<int64_t> rough;
  for (int64_t i : order)
    if (cappedAbove(curves[static_cast<std::size_t>(i)], first.bound)) rough.push_back(i);
  if (!rough.empty()) measureCurves(ctx, rough, {kRatioSecondCap, first.bound}, curves, gridTriangles, &cpu);
  run->ratioBudget = rough.empty() ? std::move(first) : allocateRatioBudget(curves, budget);
  run->ratioBudgetSeconds = cpu;
}

}  // namespace landmesh
