// The height refit's row kernels (height_refit.hpp) against the loops they
// stand for: the same terms, the same sums bit for bit, the same decisions
// and interval.
#include "landmesh/simplify/height_refit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/raster_row_support.hpp"
#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "simplify/simplify_test_support.hpp"
#include "simplify/working_mesh_support.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {

using test::bitsOf;
using test::randomRow;
using test::Row;

TEST(HeightRefitKernels, MatchTheirScalarDefinitions) {
  std::mt19937_64 rng(20261219);
  std::uniform_real_distribution<double> u(-1, 1);
  int clamped = 0, unclamped = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + trial % 29;
    const Row r = randomRow(rng, n, trial % 3 == 0 ? 0.0 : 0.25);
    const TrianglePlane hat{r.xs[0] + u(rng), r.y + u(rng), trial % 5 == 0 ? 0.0 : 0.5 + 0.5 * u(rng),
                            0.3 * u(rng), 0.3 * u(rng)};
    std::uniform_int_distribution<int> pick(0, n - 1);
    int c0 = pick(rng), c1 = pick(rng);
    if (c0 > c1) std::swap(c0, c1);
    if (trial % 7 == 0) c1 = c0 - 1;
    // The scalar loop the kernel stands for.
    const std::size_t start = trial % 4;  // terms already in the buffers from earlier rows
    std::vector<double> Rs(start + n + 2, 0.5), Ls(start + n + 2, 0.25), Rk = Rs, Lk = Ls;
    double ll = 0.125 * (trial % 3), lr = -0.0625 * (trial % 5), wr = 0.01 * (trial % 11);
    double kll = ll, klr = lr, kwr = wr;
    std::size_t k = start;
    for (int c = c0; c <= c1; ++c) {
      const float z = r.z[c];
      if (std::isnan(z)) continue;
      const double x = r.xs[c];
      const double l = hat.at(x, r.y), res = double(z) - r.plane.at(x, r.y);
      ll += l * l;
      lr += l * res;
      wr = std::max(wr, std::fabs(res));
      Rs[k] = res, Ls[k] = l, ++k;
    }
    const std::size_t kk = rowRefitTerms(r.xs.data(), r.z.data(), c0, c1, hat, r.plane, r.y, Rk.data(), Lk.data(),
                                         start, &kll, &klr, &kwr);
    ASSERT_EQ(kk, k) << "trial " << trial;
    EXPECT_EQ(bitsOf(kll), bitsOf(ll)) << "trial " << trial;
    EXPECT_EQ(bitsOf(klr), bitsOf(lr)) << "trial " << trial;
    EXPECT_EQ(bitsOf(kwr), bitsOf(wr)) << "trial " << trial;
    for (std::size_t i = 0; i < k; ++i) {
      ASSERT_EQ(bitsOf(Rk[i]), bitsOf(Rs[i])) << "trial " << trial << " term " << i;
      ASSERT_EQ(bitsOf(Lk[i]), bitsOf(Ls[i])) << "trial " << trial << " term " << i;
    }
    if (trial % 6 == 0)
      for (std::size_t i = 0; i < k; i += 3) Ls[i] = 0;  // terms that do not constrain
    // Scalar step test and interval.
    const double cap = trial % 9 == 0 ? 0.0 : 3 + 3 * u(rng);
    const double dz = (trial % 2 ? 0.3 : 30) * u(rng);
    bool within = true;
    double lo = -INFINITY, hi = INFINITY;
    for (std::size_t i = 0; i < k; ++i) {
      const double m = dz * Ls[i];
      if (Ls[i] != 0 && !(std::fabs(Rs[i] - m) <= cap - 1e-12 * (std::fabs(Rs[i]) + cap + std::fabs(m)))) within = false;
      if (Ls[i] == 0) continue;
      const double b1 = (Rs[i] - cap) / Ls[i], b2 = (Rs[i] + cap) / Ls[i];
      lo = std::max(lo, std::min(b1, b2));
      hi = std::min(hi, std::max(b1, b2));
    }
    EXPECT_EQ(refitStepWithinCap(Rs.data(), Ls.data(), k, dz, cap), within) << "trial " << trial;
    (within ? unclamped : clamped) += 1;
    double klo = 0, khi = 0;
    refitStepInterval(Rs.data(), Ls.data(), k, cap, &klo, &khi);
    EXPECT_EQ(klo, lo) << "trial " << trial;  // (== : the ends may differ only in the sign of a zero)
    EXPECT_EQ(khi, hi) << "trial " << trial;
  }
  EXPECT_GT(clamped, 300);  // both outcomes of the step test were exercised
  EXPECT_GT(unclamped, 300);
}


// A working mesh before the refit: in error mode the bulk mesh and the heap
// at `bound`, as the driver leaves it; in ratio mode a coarse greedy mesh
// of `share` of the grid's triangles (errors of metres).
struct Before {
  bool ratio;
  double bound, share;
};
std::unique_ptr<test::WorkingMesh> meshBeforeRefit(const HeightGrid& g, const Before& b, TopologyRules rules = {}) {
  TileMesh start;
  if (b.ratio) {
    GreedyInsertionOptions gio;
    gio.bound = kGreedyRatioFloor;
    gio.maxTriangles = std::llround(b.share * double(buildGridMesh(g).triangles.size()));
    EXPECT_TRUE(greedyInsertionFromGrid(g, &start, gio));
  } else {
    start = test::bulkMesh(g, b.bound);
  }
  auto w = std::make_unique<test::WorkingMesh>(g, std::move(start), rules);
  if (!b.ratio) w->heap.run(b.bound, 0, true);
  return w;
}

// The schedule's refit of each mode: in error mode a growth of 1 and the
// bound's margin, in ratio mode two passes at 1.1, no limit.
void refit(test::WorkingMesh& w, const Before& b, const RefitRules& rules) {
  if (b.ratio) refitHeights(w.topology, rules, 2, 1.1, std::numeric_limits<double>::infinity());
  else refitHeights(w.topology, rules, 1, 1.0, b.bound - kBoundMargin);
}

// The same triangles and the same x, y of every vertex, the heights of
// window-border vertices unchanged, and a lower (never higher) RMSE; in
// error mode the bound still holds.
void expectRefitOnlyLowersRmse(const HeightGrid& g, const std::string& name) {
  const TileMesh grid = buildGridMesh(g);
  for (const Before& b : {Before{true, 0, 0.01}, Before{false, 0.2, 0}}) {
    SCOPED_TRACE(name + (b.ratio ? ", coarse" : ", max-error 0.2"));
    auto w = meshBeforeRefit(g, b);
    const TileMesh before = w->result();
    refit(*w, b, RefitRules{});
    const TileMesh after = w->result();
    test::expectTileInvariants(grid, after, g);
    ASSERT_EQ(after.positions.size(), before.positions.size());
    EXPECT_TRUE(after.triangles == before.triangles);
    int moved = 0;
    for (std::size_t v = 0; v < after.positions.size(); ++v) {
      const Vec3 &p = after.positions[v], &q = before.positions[v];
      EXPECT_EQ(p.x, q.x);
      EXPECT_EQ(p.y, q.y);
      if (w->topology.onWindowBorder(p)) EXPECT_EQ(p.z, q.z) << "a border vertex moved";
      moved += p.z != q.z;
    }
    EXPECT_GT(moved, 0);
    const VerticalError ea = measureVerticalError(after, g, test::windowRect(g));
    const VerticalError eb = measureVerticalError(before, g, test::windowRect(g));
    EXPECT_LE(ea.rmse, eb.rmse * 1.001) << "refit raised the RMSE";
    EXPECT_LT(ea.rmse, eb.rmse) << "refit changed nothing measurable";
    if (!b.ratio) EXPECT_LE(ea.max, b.bound);
  }
}

TEST(HeightRefit, OnlyLowersRmse) {
  for (uint32_t seed = 1; seed <= 3; ++seed)
    for (bool holes : {false, true})
      expectRefitOnlyLowersRmse(test::scene(seed, 150 + 20 * seed, 140, holes),
                                "seed " + std::to_string(seed) + (holes ? " holes" : ""));
}

TEST(HeightRefit, OnlyLowersRmseOnRealDsms) {
  LANDMESH_REQUIRE_SHARED(bresse, "ign-bresse-village/dsm_050cm_filled.tif");
  LANDMESH_REQUIRE_SHARED(montpellier, "ign-montpellier-centre/dsm_050cm_holes.tif");
  for (const std::string& dsm : {bresse, montpellier}) {
    HeightGrid g;
    ASSERT_TRUE(test::readDsm(dsm, "", &g));
    expectRefitOnlyLowersRmse(g, dsm);
  }
}

// Hole outlines take part (their heights only: the holes and the footprint
// stay); window-border vertices only with borderHeights (the pipeline's
// leaf tiles, whose window border is overlap); each lowers the RMSE further
// and the error bound still holds.
TEST(HeightRefit, MovesHoleOutlinesAndOnRequestTheBorder) {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const HeightGrid g = test::scene(seed, 160, 150, true);
    const TileMesh grid = buildGridMesh(g);
    for (const Before& b : {Before{true, 0, 0.05}, Before{false, 0.2, 0}}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + (b.ratio ? " coarse" : " max-error"));
      auto none = meshBeforeRefit(g, b), inner = meshBeforeRefit(g, b), all = meshBeforeRefit(g, b);
      refit(*inner, b, RefitRules{false, true});
      refit(*all, b, RefitRules{true, true});
      const TileMesh a = none->result(), bi = inner->result(), c = all->result();
      test::expectTileInvariants(grid, c, g);
      ASSERT_TRUE(a.triangles == bi.triangles && a.triangles == c.triangles);
      // Boundary vertices: on an edge of one triangle only.
      std::map<std::pair<uint32_t, uint32_t>, int> edgeUses;
      for (const Tri& t : a.triangles)
        for (int k = 0; k < 3; ++k) ++edgeUses[std::minmax(t.v[k], t.v[(k + 1) % 3])];
      std::vector<char> boundary(a.positions.size(), 0);
      for (const auto& [e, uses] : edgeUses)
        if (uses == 1) boundary[e.first] = boundary[e.second] = 1;
      int outlineMoved = 0, borderMovedInner = 0, borderMovedAll = 0;
      for (std::size_t v = 0; v < a.positions.size(); ++v) {
        EXPECT_EQ(a.positions[v].x, c.positions[v].x);
        EXPECT_EQ(a.positions[v].y, c.positions[v].y);
        if (!boundary[v]) continue;
        if (none->topology.onWindowBorder(a.positions[v])) {
          borderMovedInner += bi.positions[v].z != a.positions[v].z;
          borderMovedAll += c.positions[v].z != a.positions[v].z;
        } else {
          outlineMoved += bi.positions[v].z != a.positions[v].z;
        }
      }
      EXPECT_GT(outlineMoved, 0) << "no hole-outline vertex was refit";
      EXPECT_EQ(borderMovedInner, 0) << "a window-border vertex moved without borderHeights";
      EXPECT_GT(borderMovedAll, 0) << "borderHeights moved no window-border vertex";
      const Rect w = test::windowRect(g);
      const double ra = measureVerticalError(a, g, w).rmse, rb = measureVerticalError(bi, g, w).rmse,
                   rc = measureVerticalError(c, g, w).rmse;
      EXPECT_LT(rb, ra);
      EXPECT_LE(rc, rb * 1.001);
      if (!b.ratio) EXPECT_LE(measureVerticalError(c, g, w).max, b.bound);
    }
  }
}

}  // namespace
}  // namespace landmesh
