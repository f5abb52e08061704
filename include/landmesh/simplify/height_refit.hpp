// Height refit, the last stage of step 3: Gauss-Seidel passes over the
// vertices move each one vertically towards the height that minimises the
// squared vertical error of the pixels under its fan (the least-squares
// heights for the kept triangulation; x, y and the triangles stay, so
// nothing flips seen from above). Each step is clamped so that no pixel of
// the fan ends further from the surface than `growth` times the fan's worst
// error before the step, and never beyond `limit`: with growth 1 and the
// bound's margin as limit (error mode) every bound the mesh met still
// holds.
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/simplify/tile_topology.hpp"

namespace landmesh {

struct RefitRules {
  // Which vertices move: interior and hole-outline vertices always; the
  // others (window border, hole corners, non-manifold points) when
  // borderHeights, or, with bordersSlide, when off the window border
  // (SimplifyOptions::refitBorderHeights, bordersSlide).
  bool borderHeights = false;
  bool bordersSlide = true;
};

// `passes` passes over the live vertices in index order (deterministic).
// growth >= 1; limit in metres (infinity: none). A fan already beyond
// `limit` is left as it is.
void refitHeights(TileTopology& topology, const RefitRules& rules, int passes, double growth, double limit);

// The refit's row kernels, two pixels at a time where SSE2 is there, bit
// for bit their scalar definitions (see the row kernels of
// core/triangle_raster.hpp for why that matters).
//

// One row of a fan triangle: for each valid column c of c0..c1, in order,
// l = hat.at(x, y) and r = z[c] - plane.at(x, y) (x = xs[c]) are appended
// to L and R at index k, l * l is added to *ll and l * r to *lr pixel after
// pixel (the scalar order of the sums), and *worst is raised to |r|. NaN
// heights (nodata) are skipped. Returns k past the appended terms; R and L
// must hold k + c1 - c0 + 1 entries.
inline std::size_t rowRefitTerms(const double* xs, const float* z, int c0, int c1, const TrianglePlane& hat,
                                 const TrianglePlane& plane, double y, double* R, double* L, std::size_t k,
                                 double* ll, double* lr, double* worst) {
  double sll = *ll, slr = *lr, wr = *worst;
  auto one = [&](int c) {
    const float zc = z[c];
    if (std::isnan(zc)) return;
    const double l = hat.at(xs[c], y), r = double(zc) - plane.at(xs[c], y);
    sll += l * l;
    slr += l * r;
    wr = std::max(wr, std::fabs(r));
    R[k] = r, L[k] = l, ++k;
  };
  int c = c0;
#if defined(__SSE2__)
  const raster_detail::TwoLanePlane h2(hat, y), p2(plane, y);
  const __m128d mask = raster_detail::absMask();
  __m128d m = _mm_setzero_pd();
  for (; c < c1; c += 2) {
    const __m128d zz = raster_detail::twoHeights(z + c);
    if (_mm_movemask_pd(_mm_cmpunord_pd(zz, zz))) {  // a hole in the pair: pixel by pixel
      one(c), one(c + 1);
      continue;
    }
    const __m128d x = _mm_loadu_pd(xs + c);
    const __m128d l = h2.at(x), r = _mm_sub_pd(zz, p2.at(x));
    const __m128d l2 = _mm_mul_pd(l, l), lrv = _mm_mul_pd(l, r);
    sll += _mm_cvtsd_f64(l2);
    sll += _mm_cvtsd_f64(_mm_unpackhi_pd(l2, l2));
    slr += _mm_cvtsd_f64(lrv);
    slr += _mm_cvtsd_f64(_mm_unpackhi_pd(lrv, lrv));
    m = _mm_max_pd(_mm_and_pd(r, mask), m);
    _mm_storeu_pd(R + k, r);
    _mm_storeu_pd(L + k, l);
    k += 2;
  }
  wr = std::max(wr, raster_detail::largerLane(m));  // a maximum in any order: the same number
#endif
  for (; c <= c1; ++c) one(c);
  *ll = sll, *lr = slr, *worst = wr;
  return k;
}

// Whether the step dz keeps every term (R[i], L[i]) with L[i] != 0 within
// cap with a relative margin: |R - dz L| <= cap - 1e-12 (|R| + cap + |dz L|).
inline bool refitStepWithinCap(const double* R, const double* L, std::size_t n, double dz, double cap) {
  std::size_t i = 0;
#if defined(__SSE2__)
  const __m128d vdz = _mm_set1_pd(dz), vcap = _mm_set1_pd(cap), eps = _mm_set1_pd(1e-12),
                mask = raster_detail::absMask(), zero = _mm_setzero_pd();
  for (; i + 1 < n; i += 2) {
    const __m128d r = _mm_loadu_pd(R + i), l = _mm_loadu_pd(L + i);
    const __m128d mv = _mm_mul_pd(vdz, l);
    const __m128d lhs = _mm_and_pd(_mm_sub_pd(r, mv), mask);
    const __m128d rhs =
        _mm_sub_pd(vcap, _mm_mul_pd(eps, _mm_add_pd(_mm_add_pd(_mm_and_pd(r, mask), vcap), _mm_and_pd(mv, mask))));
    if (_mm_movemask_pd(_mm_and_pd(_mm_cmpneq_pd(l, zero), _mm_cmpnle_pd(lhs, rhs)))) return false;
  }
#endif
  for (; i < n; ++i) {
    const double m = dz * L[i];
    if (L[i] != 0 && !(std::fabs(R[i] - m) <= cap - 1e-12 * (std::fabs(R[i]) + cap + std::fabs(m)))) return false;
  }
  return true;
}

// The steps dz that keep every term with L[i] != 0 within cap, |R - dz L|
// <= cap: the intersection [*lo, *hi] of [(R - cap) / L, (R + cap) / L]
// (ends in either order; -inf, inf when no term constrains).
inline void refitStepInterval(const double* R, const double* L, std::size_t n, double cap, double* lo, double* hi) {
  double a = -std::numeric_limits<double>::infinity(), b = std::numeric_limits<double>::infinity();
  std::size_t i = 0;
#if defined(__SSE2__)
  const __m128d vcap = _mm_set1_pd(cap), zero = _mm_setzero_pd();
  __m128d va = _mm_set1_pd(a), vb = _mm_set1_pd(b);
  for (; i + 1 < n; i += 2) {
    const __m128d r = _mm_loadu_pd(R + i), l = _mm_loadu_pd(L + i);
    const __m128d b1 = _mm_div_pd(_mm_sub_pd(r, vcap), l), b2 = _mm_div_pd(_mm_add_pd(r, vcap), l);
    const __m128d use = _mm_cmpneq_pd(l, zero);  // the other lanes keep their bounds
    const __m128d mn = _mm_or_pd(_mm_and_pd(use, _mm_min_pd(b1, b2)), _mm_andnot_pd(use, va));
    const __m128d mx = _mm_or_pd(_mm_and_pd(use, _mm_max_pd(b1, b2)), _mm_andnot_pd(use, vb));
    va = _mm_max_pd(va, mn);
    vb = _mm_min_pd(vb, mx);
  }
  const double a0 = _mm_cvtsd_f64(va), a1 = _mm_cvtsd_f64(_mm_unpackhi_pd(va, va));
  const double b0 = _mm_cvtsd_f64(vb), b1 = _mm_cvtsd_f64(_mm_unpackhi_pd(vb, vb));
  a = std::max(a0, a1), b = std::min(b0, b1);
#endif
  for (; i < n; ++i) {
    if (L[i] == 0) continue;
    const double b1 = (R[i] - cap) / L[i], b2 = (R[i] + cap) / L[i];
    a = std::max(a, std::min(b1, b2));
    b = std::min(b, std::max(b1, b2));
  }
  *lo = a, *hi = b;
}

}  // namespace landmesh
