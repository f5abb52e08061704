#include "landmesh/simplify/height_refit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace landmesh {

using enum VertexKind;

namespace {

bool refitsHeightOf(const TileTopology& topology, const RefitRules& rules, uint32_t v) {
  const VertexKind k = topology.kind(v);
  if (k == kDead || topology.trianglesOf(v).empty()) return false;
  if (k == kFree || k == kHoleLine || rules.borderHeights) return true;
  return rules.bordersSlide && !topology.onWindowBorder(topology.position(v));
}

}  // namespace

// For a vertex v the mesh over its fan is z_mesh + dz * lambda_v (lambda_v
// the hat function of v: 1 at v, 0 at its triangles' other vertices), so the
// squared error of the fan's pixels is smallest at dz = sum lambda (z -
// z_mesh) / sum lambda^2. Each step never raises the total (the objective is
// convex and the step is its exact minimum along v's height) unless the
// clamp shortens it. A pixel on an edge of the fan counts for both
// triangles.
void refitHeights(TileTopology& topology, const RefitRules& rules, int passes, double growth, double limit) {
  const HeightGrid& grid = topology.grid();
  const GridFrame frame = GridFrame::of(grid);
  const uint32_t n = static_cast<uint32_t>(topology.vertexCount());
  const double* xs = grid.xs.data();
  // Each triangle's pixel rows (row, first and last column), rasterised once
  // for its three corners and every pass (x and y never move).
  struct PixelSpan {
    int row, colLo, colHi;
  };
  std::vector<uint32_t> spanStart(topology.triangleCount(), kNoIndex), spanEnd(topology.triangleCount(), 0);
  std::vector<PixelSpan> spans;
  std::vector<double> R, L;  // residual and lambda per fan pixel (grown, never shrunk)
  for (int pass = 0; pass < passes; ++pass) {
    for (uint32_t v = 0; v < n; ++v) {
      if (!refitsHeightOf(topology, rules, v)) continue;
      double sumLL = 0, sumLR = 0, worst = 0;
      std::size_t m = 0;  // fan pixels in R, L
      for (uint32_t t : topology.trianglesOf(v)) {
        const Tri& tr = topology.triangle(t);
        Vec3 q[3], hat[3];
        for (int k = 0; k < 3; ++k) {
          q[k] = topology.position(tr.v[k]);
          hat[k] = {q[k].x, q[k].y, tr.v[k] == v ? 1.0 : 0.0};
        }
        const TrianglePlane plane = planeOf(q[0], q[1], q[2]);
        const TrianglePlane lambda = planeOf(hat[0], hat[1], hat[2]);
        if (spanStart[t] == kNoIndex) {
          spanStart[t] = uint32_t(spans.size());
          forEachPixelRowInTriangle(grid, frame, q[0], q[1], q[2], [&](int row, int colLo, int colHi) {
            spans.push_back({row, colLo, colHi});
            return true;
          });
          spanEnd[t] = uint32_t(spans.size());
        }
        for (uint32_t sp = spanStart[t]; sp < spanEnd[t]; ++sp) {
          const int row = spans[sp].row, colLo = spans[sp].colLo, colHi = spans[sp].colHi;
          const double y = grid.ys[row];
          const float* zr = grid.z.data() + std::size_t(row) * grid.width;
          const std::size_t need = m + std::size_t(colHi - colLo + 1);
          if (R.size() < need) R.resize(2 * need), L.resize(2 * need);
          m = rowRefitTerms(xs, zr, colLo, colHi, lambda, plane, y, R.data(), L.data(), m, &sumLL, &sumLR, &worst);
        }
      }
      if (!(sumLL > 1e-12)) continue;
      double dz = sumLR / sumLL;
      // Clamped so that no pixel of the fan ends further from the surface
      // than growth times the fan's worst pixel before the step:
      // |r - dz l| <= growth * worst (the interval holds dz = 0).
      if (worst > limit) continue;
      const double cap = std::min(growth * worst, limit);
      // When dz keeps every pixel within the cap with a margin rounding
      // cannot cross, it lies inside every pixel's interval and the clamp
      // would leave it as it is (no division per pixel). Pixels with l == 0
      // do not constrain the step (l < 0: a centre just outside, taken by
      // the rasteriser's slack).
      if (!refitStepWithinCap(R.data(), L.data(), m, dz, cap)) {
        double lo, hi;
        refitStepInterval(R.data(), L.data(), m, cap, &lo, &hi);
        dz = std::clamp(dz, std::min(lo, 0.0), std::max(hi, 0.0));
      }
      // Steps under a nanometre are rounding (an exact fit, a bound of 0):
      // moving by them could only add rounding to the errors.
      if (!(std::fabs(dz) >= 1e-9)) continue;
      topology.setHeight(v, topology.position(v).z + dz);
    }
  }
}

}  // namespace landmesh
