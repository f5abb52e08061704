#include "landmesh/simplify/stage_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double greedyStepTolerance(double bound) {
  const double t = kGreedyStepFactor * bound;
  return t > 0 && std::isfinite(t) ? std::max(t, kGreedyStepMinimum) : kInf;
}

BulkStagePlan planBulkStage(const SimplifyOptions& options, int width, int height, bool useColor) {
  BulkStagePlan p;
  p.run = options.method != SimplifyMethod::kPlainHeap && options.method != SimplifyMethod::kPaper &&
          (options.bulkStage == BulkStage::kAlways ||
           (options.bulkStage == BulkStage::kAuto && int64_t(width) * height >= kBulkMinPixels));
  const bool ratio = options.ratio > 0;
  p.bound = !ratio                      ? options.maxError
            : options.budgetBound > 0 ? kRatioBudgetBulkShare * options.budgetBound
                                      : kRatioBulkBound;
  p.stepTolerance = greedyStepTolerance(p.bound);
  p.colorTolerance = useColor && ratio ? kRatioBulkColorTolerance : 0.0;
  return p;
}

StageSchedule planHeapStages(const SimplifyOptions& options, double bulkBound) {
  StageSchedule s;
  const bool ratio = options.ratio > 0;
  if (options.method == SimplifyMethod::kPlainHeap) {
    s.stages.push_back({ratio ? kInf : options.maxError, false, 0, 0});
    return s;
  }
  const double budget = ratio ? options.budgetBound : 0.0;
  if (budget > 0) {
    s.stages.push_back({budget, true, 1, 0});
  } else if (ratio) {
    for (double b = bulkBound > 0 ? bulkBound : kRatioFirstBound; b < kRatioLastBound; b *= 2)
      s.stages.push_back({b, true, 0, 0});
    s.stages.push_back({kInf, true, 0, 0});
  } else if (bulkBound > 0) {
    s.stages.push_back({options.maxError, true, 0, kHeapStopShare});
  } else {
    for (double f : {0.25, 0.5, 1.0}) s.stages.push_back({options.maxError * f, true, 0, kHeapStopShare});
  }
  // Error mode: flips at the bound the result must meet (rounds at smaller
  // bounds cost more than they save on real surfaces).
  if (!ratio)
    for (HeapStage& h : s.stages) h.flipRounds = h.bound == s.stages.back().bound ? 1 : 0;
  s.flipPassesPerRound = 1;
  s.flipMinGain = 0.01;
  const bool unbounded = ratio && budget <= 0;
  s.refitPasses = unbounded ? 2 : 1;
  s.refitGrowth = unbounded ? 1.1 : 1.0;
  s.refitLimit = unbounded ? kInf : (ratio ? budget : options.maxError) - kBoundMargin;
  return s;
}

}  // namespace landmesh
