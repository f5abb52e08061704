#include "landmesh/simplify/stage_schedule.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> boundsOf(const StageSchedule& s) {
  std::vector<double> b;
  for (const HeapStage& h : s.stages) b.push_back(h.bound);
  return b;
}
std::vector<int> flipsOf(const StageSchedule& s) {
  std::vector<int> f;
  for (const HeapStage& h : s.stages) f.push_back(h.flipRounds);
  return f;
}

TEST(StageSchedule, ErrorModeOverTheBulkMeshIsOneStageWithFlipsAndAnExactRefit) {
  SimplifyOptions o;
  o.maxError = 0.5;
  const StageSchedule s = planHeapStages(o, 0.5);
  EXPECT_EQ(boundsOf(s), (std::vector<double>{0.5}));
  EXPECT_EQ(flipsOf(s), (std::vector<int>{1}));
  EXPECT_TRUE(s.stages[0].bucketQueue);
  EXPECT_EQ(s.stages[0].stopShare, kHeapStopShare);
  EXPECT_EQ(s.flipPassesPerRound, 1);
  EXPECT_EQ(s.refitPasses, 1);
  EXPECT_EQ(s.refitGrowth, 1.0);
  EXPECT_EQ(s.refitLimit, 0.5 - kBoundMargin);
}

TEST(StageSchedule, ErrorModeFromTheGridMeshGrowsTheBoundInThreeStages) {
  SimplifyOptions o;
  o.maxError = 0.4;
  const StageSchedule s = planHeapStages(o, 0.0);
  EXPECT_EQ(boundsOf(s), (std::vector<double>{0.1, 0.2, 0.4}));
  EXPECT_EQ(flipsOf(s), (std::vector<int>{0, 0, 1}));
  for (const HeapStage& h : s.stages) EXPECT_EQ(h.stopShare, kHeapStopShare);
  // A bound of 0: every stage is the last one's.
  o.maxError = 0;
  EXPECT_EQ(flipsOf(planHeapStages(o, 0.0)), (std::vector<int>{1, 1, 1}));
}

TEST(StageSchedule, RatioModeDoublesFromTheBulkBoundWithoutFlips) {
  SimplifyOptions o;
  o.ratio = 0.01;
  const StageSchedule s = planHeapStages(o, kRatioBulkBound);
  std::vector<double> expected;
  for (double b = kRatioBulkBound; b < kRatioLastBound; b *= 2) expected.push_back(b);
  expected.push_back(kInf);
  EXPECT_EQ(boundsOf(s), expected);
  EXPECT_EQ(s.stages.front().bound, 0.8);
  EXPECT_EQ(s.stages[s.stages.size() - 2].bound, 102.4);
  for (const HeapStage& h : s.stages) EXPECT_EQ(h.flipRounds, 0);
  for (const HeapStage& h : s.stages) EXPECT_EQ(h.stopShare, 0.0) << "ratio mode's target decides";
  EXPECT_EQ(s.refitPasses, 2);
  EXPECT_EQ(s.refitGrowth, 1.1);
  EXPECT_EQ(s.refitLimit, kInf);
  // From the grid mesh: from kRatioFirstBound.
  const StageSchedule g = planHeapStages(o, 0.0);
  EXPECT_EQ(g.stages.front().bound, kRatioFirstBound);
  EXPECT_EQ(g.stages.size(), 13u);  // 0.05 .. 102.4, then unbounded
}

// A budget shared over the raster: one stage at the tile's bound, with a
// flip round, the bulk stage sized from it, the refit held to it.
TEST(StageSchedule, RatioModeWithABudgetBoundIsOneStageAtItWithAnExactRefit) {
  SimplifyOptions o;
  o.ratio = 0.02;
  o.budgetTriangles = 1000;
  o.budgetBound = 3.0;
  EXPECT_EQ(planBulkStage(o, 512, 512, true).bound, kRatioBudgetBulkShare * 3.0);
  EXPECT_EQ(planBulkStage(o, 512, 512, true).stepTolerance, greedyStepTolerance(kRatioBudgetBulkShare * 3.0));
  const StageSchedule s = planHeapStages(o, kRatioBudgetBulkShare * 3.0);
  EXPECT_EQ(boundsOf(s), (std::vector<double>{3.0}));
  EXPECT_EQ(flipsOf(s), (std::vector<int>{1}));
  EXPECT_EQ(s.stages[0].stopShare, 0.0);
  EXPECT_EQ(s.refitPasses, 1);
  EXPECT_EQ(s.refitGrowth, 1.0);
  EXPECT_EQ(s.refitLimit, 3.0 - kBoundMargin);
  // Without the bound, the share per tile's schedule.
  o.budgetBound = 0;
  EXPECT_EQ(planBulkStage(o, 512, 512, true).bound, kRatioBulkBound);
  EXPECT_EQ(planHeapStages(o, kRatioBulkBound).stages.back().bound, kInf);
}

TEST(StageSchedule, PlainHeapIsOneStageAlone) {
  SimplifyOptions o;
  o.method = SimplifyMethod::kPlainHeap;
  o.maxError = 0.3;
  StageSchedule s = planHeapStages(o, 0.0);
  EXPECT_EQ(boundsOf(s), (std::vector<double>{0.3}));
  EXPECT_FALSE(s.stages[0].bucketQueue);
  EXPECT_EQ(s.stages[0].flipRounds, 0);
  EXPECT_EQ(s.stages[0].stopShare, 0.0) << "the reference heap runs until nothing passes";
  EXPECT_EQ(s.refitPasses, 0);
  o.ratio = 0.02;
  s = planHeapStages(o, 0.0);
  EXPECT_EQ(boundsOf(s), (std::vector<double>{kInf}));
}

TEST(StageSchedule, BulkStageRunsOnLargeWindowsUnlessOff) {
  SimplifyOptions o;
  o.maxError = 0.3;
  EXPECT_TRUE(planBulkStage(o, 128, 128, false).run);
  EXPECT_FALSE(planBulkStage(o, 128, 127, false).run);
  o.bulkStage = BulkStage::kAlways;
  EXPECT_TRUE(planBulkStage(o, 5, 5, false).run);
  o.bulkStage = BulkStage::kOff;
  EXPECT_FALSE(planBulkStage(o, 1000, 1000, false).run);
  o.bulkStage = BulkStage::kAuto;
  o.method = SimplifyMethod::kPlainHeap;
  EXPECT_FALSE(planBulkStage(o, 1000, 1000, false).run);
  o.method = SimplifyMethod::kImproved;
  BulkStagePlan p = planBulkStage(o, 1000, 1000, true);
  EXPECT_EQ(p.bound, 0.3);
  EXPECT_EQ(p.stepTolerance, greedyStepTolerance(0.3));
  EXPECT_EQ(p.colorTolerance, 0.0);
  o.ratio = 0.01;
  p = planBulkStage(o, 1000, 1000, true);
  EXPECT_EQ(p.bound, kRatioBulkBound);
  EXPECT_EQ(p.colorTolerance, kRatioBulkColorTolerance);
  EXPECT_EQ(planBulkStage(o, 1000, 1000, false).colorTolerance, 0.0);
}

TEST(StageSchedule, GreedyStepToleranceHasAFloorAndNoneForNoBound) {
  EXPECT_EQ(greedyStepTolerance(0.5), kGreedyStepFactor * 0.5);
  EXPECT_EQ(greedyStepTolerance(0.05), kGreedyStepMinimum);
  EXPECT_EQ(greedyStepTolerance(0.0), kInf);
  EXPECT_EQ(greedyStepTolerance(kInf), kInf);
}

}  // namespace
}  // namespace landmesh
