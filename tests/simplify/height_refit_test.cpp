// The height refit's row kernels (height_refit.hpp) against the loops they
// stand for: the same terms, the same sums bit for bit, the same decisions
// and interval.
#include "landmesh/simplify/height_refit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/raster_row_support.hpp"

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

}  // namespace
}  // namespace landmesh
