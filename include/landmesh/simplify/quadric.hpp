// The symmetric 4x4 quadric of Garland & Heckbert 1997 ("Surface
// simplification using quadric error metrics", SIGGRAPH 97), stored as its
// 10 distinct coefficients: Q(p) = sum_i w_i (n_i . p + d_i)^2 over planes.
// Coordinates are tile-local metres (subtract a tile origin first: the
// squares of raster-frame coordinates lose precision).
#pragma once

#include <cmath>

namespace landmesh {

struct Quadric {
  double a2 = 0, ab = 0, ac = 0, ad = 0, b2 = 0, bc = 0, bd = 0, c2 = 0, cd = 0, d2 = 0;

  // Adds w (a x + b y + c z + d)^2; (a, b, c) a unit normal.
  void addPlane(double a, double b, double c, double d, double w) {
    a2 += w * a * a; ab += w * a * b; ac += w * a * c; ad += w * a * d;
    b2 += w * b * b; bc += w * b * c; bd += w * b * d;
    c2 += w * c * c; cd += w * c * d; d2 += w * d * d;
  }

  Quadric& operator+=(const Quadric& o) {
    a2 += o.a2; ab += o.ab; ac += o.ac; ad += o.ad; b2 += o.b2;
    bc += o.bc; bd += o.bd; c2 += o.c2; cd += o.cd; d2 += o.d2;
    return *this;
  }
  friend Quadric operator+(Quadric a, const Quadric& b) { return a += b; }

  // Q(p), clamped at 0 against rounding.
  double eval(double x, double y, double z) const {
    const double e = a2 * x * x + 2 * ab * x * y + 2 * ac * x * z + b2 * y * y + 2 * bc * y * z + c2 * z * z +
                     2 * (ad * x + bd * y + cd * z) + d2;
    return e > 0 ? e : 0;
  }

  // The minimiser of Q (the 3x3 system A p = -b of GH97 section 4), when A
  // is well conditioned (|det A| > 1e-9 trace(A)^3); false when singular
  // (flat or single-crease neighbourhoods), and the caller falls back.
  bool minimizer(double* x, double* y, double* z) const {
    const double c00 = b2 * c2 - bc * bc, c01 = bc * ac - ab * c2, c02 = ab * bc - b2 * ac;
    const double det = a2 * c00 + ab * c01 + ac * c02;
    const double tr = a2 + b2 + c2;
    if (!(std::fabs(det) > 1e-9 * tr * tr * tr)) return false;
    const double c11 = a2 * c2 - ac * ac, c12 = ab * ac - a2 * bc, c22 = a2 * b2 - ab * ab;
    const double r0 = -ad, r1 = -bd, r2 = -cd;
    *x = (c00 * r0 + c01 * r1 + c02 * r2) / det;
    *y = (c01 * r0 + c11 * r1 + c12 * r2) / det;
    *z = (c02 * r0 + c12 * r1 + c22 * r2) / det;
    return std::isfinite(*x) && std::isfinite(*y) && std::isfinite(*z);
  }
};

}  // namespace landmesh
