// The simplifier's row kernels (triangle_raster.hpp: two pixels at a time
// where SSE2 is there; the height refit's) against their scalar definitions, bit for bit, and
// the 4-ary queue (quad_heap.hpp) against a sorted order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "landmesh/simplify/quad_heap.hpp"
#include "landmesh/simplify/triangle_raster.hpp"

namespace landmesh {
namespace {

uint64_t bitsOf(double d) {
  uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

// One random row: centres about 0.2 m apart at a few hundred metres (so the
// subtractions round), heights with NaN holes, a plane through it.
struct Row {
  std::vector<double> xs;
  std::vector<float> z;
  TrianglePlane plane;
  double y, base;
};

Row randomRow(std::mt19937_64& rng, int n, double nanShare) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<double> share(0, 1);
  Row r;
  const double x0 = 300 + 50 * u(rng);
  for (int i = 0; i < n; ++i) {
    r.xs.push_back(x0 + 0.2 * i + 1e-9 * u(rng));
    r.z.push_back(share(rng) < nanShare ? std::numeric_limits<float>::quiet_NaN() : float(40 + 5 * u(rng)));
  }
  r.plane = {x0 + 3 * u(rng), 200 + 9 * u(rng), 40 + 2 * u(rng), 0.7 * u(rng), 0.9 * u(rng)};
  r.y = 200 + 9 * u(rng);
  r.base = r.plane.z + r.plane.gy * (r.y - r.plane.y) - r.plane.gx * r.plane.x;  // greedy insertion's row form
  return r;
}

TEST(RowKernels, MatchTheirScalarDefinitionsBitForBit) {
  std::mt19937_64 rng(20261218);
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + trial % 23;
    const Row r = randomRow(rng, n, trial % 3 == 0 ? 0.0 : 0.2);
    std::uniform_int_distribution<int> pick(0, n - 1);
    int c0 = pick(rng), c1 = pick(rng);
    if (c0 > c1) std::swap(c0, c1);
    if (trial % 7 == 0) c1 = c0 - 1;  // an empty span
    double maxDev = 0, maxPlane = 0;
    std::vector<double> best(n), bestScalar(n);
    for (int c = 0; c < n; ++c) best[c] = bestScalar[c] = (c % 4 == 0) ? INFINITY : 0.05 * c;
    for (int c = c0; c <= c1; ++c) {
      const double d1 = std::fabs(r.base + r.plane.gx * r.xs[c] - double(r.z[c]));
      maxDev = d1 > maxDev ? d1 : maxDev;
      const double d2 = std::fabs(r.plane.at(r.xs[c], r.y) - double(r.z[c]));
      maxPlane = d2 > maxPlane ? d2 : maxPlane;
      if (!std::isnan(r.z[c])) bestScalar[c] = std::min(bestScalar[c], d2);
    }
    EXPECT_EQ(bitsOf(rowMaxDeviation(r.xs.data(), r.z.data(), c0, c1, r.base, r.plane.gx)), bitsOf(maxDev))
        << "trial " << trial << " span " << c0 << ".." << c1;
    EXPECT_EQ(bitsOf(rowMaxPlaneDeviation(r.xs.data(), r.z.data(), c0, c1, r.plane, r.y)), bitsOf(maxPlane))
        << "trial " << trial;
    rowMinPlaneDeviation(r.xs.data(), r.z.data(), c0, c1, r.plane, r.y, best.data());
    for (int c = 0; c < n; ++c) ASSERT_EQ(bitsOf(best[c]), bitsOf(bestScalar[c])) << "trial " << trial << " col " << c;
  }
}

// The height refit's kernels against the loops they replace: the same terms,
// the same sums bit for bit, the same decisions and interval.
TEST(RowKernels, RefitKernelsMatchTheirScalarDefinitions) {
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
    // Scalar: refitHeights' loop before the kernel.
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

TEST(RowKernels, AllNanRowIsZero) {
  const std::vector<double> xs = {0, 1, 2, 3, 4, 5};
  const std::vector<float> z(6, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(rowMaxDeviation(xs.data(), z.data(), 0, 5, 1.0, 2.0), 0.0);
  const TrianglePlane plane{0.0, 0.0, 1.0, 2.0, 3.0};
  EXPECT_EQ(rowMaxPlaneDeviation(xs.data(), z.data(), 0, 5, plane, 1.0), 0.0);
  std::vector<double> best(6, 7.0);
  rowMinPlaneDeviation(xs.data(), z.data(), 0, 5, plane, 1.0, best.data());
  for (double b : best) EXPECT_EQ(b, 7.0);
}

struct TestEntry {
  float cost;
  uint32_t a, b, stamp;
  unsigned __int128 key() const {
    uint32_t u;
    const float c = cost + 0.0f;
    std::memcpy(&u, &c, sizeof u);
    u = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
    return (unsigned __int128)((uint64_t(u) << 32) | a) << 32 | b;
  }
};

// Pops come out in key order through any mix of pushes, pops, assign and
// purge (negative costs, -0 and ties on the cost included).
TEST(QuadHeap, PopsInKeyOrderThroughPushesPopsAndPurges) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> costs(-20, 20), ids(0, 400), op(0, 9);
  QuadHeap<TestEntry> heap;
  std::vector<TestEntry> ref;
  auto refLess = [](const TestEntry& x, const TestEntry& y) { return x.key() < y.key(); };
  std::vector<TestEntry> start;
  for (int i = 0; i < 300; ++i)
    start.push_back({float(costs(rng)) * 0.25f, uint32_t(ids(rng)), uint32_t(ids(rng)), uint32_t(i)});
  start.push_back({-0.0f, 1, 2, 0});
  start.push_back({0.0f, 1, 3, 0});
  ref = start;
  heap.assign(std::move(start));
  for (int step = 0; step < 20000; ++step) {
    const int o = op(rng);
    if (o < 5) {
      const TestEntry e{float(costs(rng)) * 0.25f, uint32_t(ids(rng)), uint32_t(ids(rng)), uint32_t(step)};
      heap.push(e);
      ref.push_back(e);
    } else if (o < 9 && !ref.empty()) {
      auto it = std::min_element(ref.begin(), ref.end(), refLess);
      ASSERT_EQ(heap.top().key(), it->key()) << "step " << step;
      heap.pop();
      ref.erase(it);
    } else if (o == 9) {
      auto drop = [&](const TestEntry& e) { return e.stamp % 3 == uint32_t(step) % 3; };
      heap.purge(drop);
      ref.erase(std::remove_if(ref.begin(), ref.end(), drop), ref.end());
    }
    ASSERT_EQ(heap.size(), ref.size());
  }
  std::sort(ref.begin(), ref.end(), refLess);
  for (const TestEntry& e : ref) {
    ASSERT_FALSE(heap.empty());
    EXPECT_EQ(heap.top().key(), e.key());
    heap.pop();
  }
  EXPECT_TRUE(heap.empty());
}

}  // namespace
}  // namespace landmesh
