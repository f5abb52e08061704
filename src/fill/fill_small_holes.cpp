// Small holes filled by harmonic interpolation of their rim (see the header).
//
// Each hole is solved on its own: the 5-point Laplacian couples only
// 4-neighbours, and two 4-connected holes are never 4-neighbours, so the
// system over all holes splits exactly into one system per hole. The system
// of a hole with n pixels: deg_k z_k - sum of z_j over its hole neighbours j
// = sum of its valid neighbours' heights, deg_k its neighbours inside the
// raster (the raster's edge is a free boundary). It is symmetric positive
// definite when the rim holds a valid pixel, and conjugate gradient solves it
// in about as many iterations as the hole is wide.
#include "landmesh/fill/fill_small_holes.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace landmesh {
namespace {

// One hole's pixels (indices into z, raster order) and its bounding box.
struct Hole {
  std::vector<int64_t> pixels;
  int minCol = 0, maxCol = 0, minRow = 0, maxRow = 0;
  bool touchesOpenSide = false;
};

// Collects the 4-connected invalid pixels around `seed` into `hole`,
// marking them in `seen`.
void floodHole(const float* z, int width, int height, OpenSides open, int64_t seed, std::vector<uint8_t>& seen,
               std::vector<int64_t>& stack, Hole& hole) {
  hole.pixels.clear();
  hole.touchesOpenSide = false;
  hole.minCol = hole.maxCol = static_cast<int>(seed % width);
  hole.minRow = hole.maxRow = static_cast<int>(seed / width);
  stack.assign(1, seed);
  seen[static_cast<std::size_t>(seed)] = 1;
  while (!stack.empty()) {
    const int64_t k = stack.back();
    stack.pop_back();
    hole.pixels.push_back(k);
    const int col = static_cast<int>(k % width), row = static_cast<int>(k / width);
    hole.minCol = std::min(hole.minCol, col), hole.maxCol = std::max(hole.maxCol, col);
    hole.minRow = std::min(hole.minRow, row), hole.maxRow = std::max(hole.maxRow, row);
    if ((col == 0 && open.west) || (col == width - 1 && open.east) || (row == 0 && open.north) ||
        (row == height - 1 && open.south))
      hole.touchesOpenSide = true;
    auto visit = [&](int64_t n) {
      if (!seen[static_cast<std::size_t>(n)] && std::isnan(z[n])) {
        seen[static_cast<std::size_t>(n)] = 1;
        stack.push_back(n);
      }
    };
    if (col > 0) visit(k - 1);
    if (col + 1 < width) visit(k + 1);
    if (row > 0) visit(k - width);
    if (row + 1 < height) visit(k + width);
  }
  std::sort(hole.pixels.begin(), hole.pixels.end());
}

// Solves the hole's Laplace system and writes its heights into z. Returns
// false (z untouched) when its rim has no valid pixel.
bool solveHole(float* z, int width, int height, const Hole& hole) {
  const std::size_t n = hole.pixels.size();
  const int bw = hole.maxCol - hole.minCol + 1, bh = hole.maxRow - hole.minRow + 1;
  // Unknown index of each pixel of the hole's bounding box (-1: not in it).
  std::vector<int32_t> local(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh), -1);
  auto localOf = [&](int64_t k) {
    return static_cast<std::size_t>(k / width - hole.minRow) * static_cast<std::size_t>(bw) +
           static_cast<std::size_t>(k % width - hole.minCol);
  };
  for (std::size_t u = 0; u < n; ++u) local[localOf(hole.pixels[u])] = static_cast<int32_t>(u);
  std::vector<double> b(n, 0.0), degree(n, 0.0);
  std::vector<int32_t> neighbours(4 * n, -1);  // hole neighbours of each unknown
  double rimSum = 0, rimMin = INFINITY, rimMax = -INFINITY;
  int64_t rimCount = 0;
  for (std::size_t u = 0; u < n; ++u) {
    const int64_t k = hole.pixels[u];
    const int col = static_cast<int>(k % width), row = static_cast<int>(k / width);
    const bool inside[4] = {col > 0, col + 1 < width, row > 0, row + 1 < height};
    const int64_t step[4] = {-1, 1, -static_cast<int64_t>(width), static_cast<int64_t>(width)};
    for (int d = 0; d < 4; ++d) {
      if (!inside[d]) continue;
      const int64_t m = k + step[d];
      degree[u] += 1.0;
      if (std::isnan(z[m])) {
        neighbours[4 * u + static_cast<std::size_t>(d)] = local[localOf(m)];
      } else {
        const double v = z[m];
        b[u] += v;
        rimSum += v, ++rimCount;
        rimMin = std::min(rimMin, v), rimMax = std::max(rimMax, v);
      }
    }
  }
  if (rimCount == 0) return false;
  std::vector<double> x(n, rimSum / static_cast<double>(rimCount));
  if (n == 1) {
    x[0] = b[0] / degree[0];
  } else {
    auto apply = [&](const std::vector<double>& v, std::vector<double>& out) {
      for (std::size_t u = 0; u < n; ++u) {
        double s = degree[u] * v[u];
        for (int d = 0; d < 4; ++d) {
          const int32_t j = neighbours[4 * u + static_cast<std::size_t>(d)];
          if (j >= 0) s -= v[static_cast<std::size_t>(j)];
        }
        out[u] = s;
      }
    };
    auto dot = [&](const std::vector<double>& p, const std::vector<double>& q) {
      double s = 0;
      for (std::size_t u = 0; u < n; ++u) s += p[u] * q[u];
      return s;
    };
    std::vector<double> r(n), p(n), ap(n);
    apply(x, ap);
    for (std::size_t u = 0; u < n; ++u) r[u] = b[u] - ap[u];
    p = r;
    double rr = dot(r, r);
    // Residual 1e-11 of the right-hand side: far below a float height's
    // rounding; the iteration cap only guards against rounding stalls.
    const double stop = 1e-22 * std::max(dot(b, b), 1e-300);
    for (std::size_t it = 0; it < 2 * n + 20 && rr > stop; ++it) {
      apply(p, ap);
      const double pap = dot(p, ap);
      if (!(pap > 0)) break;
      const double alpha = rr / pap;
      for (std::size_t u = 0; u < n; ++u) x[u] += alpha * p[u], r[u] -= alpha * ap[u];
      const double next = dot(r, r);
      const double beta = next / rr;
      rr = next;
      for (std::size_t u = 0; u < n; ++u) p[u] = r[u] + beta * p[u];
    }
  }
  // The harmonic solution lies within its boundary's range; clamping keeps
  // the solver's last rounding from overshooting it.
  for (std::size_t u = 0; u < n; ++u) z[hole.pixels[u]] = static_cast<float>(std::clamp(x[u], rimMin, rimMax));
  return true;
}

}  // namespace

int64_t fillSmallHoles(float* z, int width, int height, int maxAcross, OpenSides open, uint8_t* filled) {
  if (maxAcross < 1 || width < 1 || height < 1) return 0;
  const int64_t count = static_cast<int64_t>(width) * height;
  std::vector<uint8_t> seen(static_cast<std::size_t>(count), 0);
  std::vector<int64_t> stack;
  Hole hole;
  int64_t total = 0;
  for (int64_t k = 0; k < count; ++k) {
    if (seen[static_cast<std::size_t>(k)] || !std::isnan(z[k])) continue;
    floodHole(z, width, height, open, k, seen, stack, hole);
    const bool small = hole.maxCol - hole.minCol < maxAcross && hole.maxRow - hole.minRow < maxAcross;
    if (!small || hole.touchesOpenSide || !solveHole(z, width, height, hole)) continue;
    total += static_cast<int64_t>(hole.pixels.size());
    if (filled)
      for (int64_t p : hole.pixels) filled[p] = 1;
  }
  return total;
}

}  // namespace landmesh
