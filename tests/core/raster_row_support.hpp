// Random rows of pixel centres and heights for the row-kernel tests.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "landmesh/core/triangle_raster.hpp"

namespace landmesh::test {

inline uint64_t bitsOf(double d) {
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

inline Row randomRow(std::mt19937_64& rng, int n, double nanShare) {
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

}  // namespace landmesh::test
