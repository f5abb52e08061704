#include "landmesh/simplify/vertical_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace landmesh {

VerticalCheck::VerticalCheck(const HeightGrid& grid) : grid_(grid), frame_(GridFrame::of(grid)) {
  blocksX_ = (grid_.width + kBlock - 1) / kBlock;
  blocksY_ = (grid_.height + kBlock - 1) / kBlock;
  blocks_.assign(std::size_t(blocksX_) * blocksY_, BlockPlane{});
}

bool VerticalCheck::rowWithin(const TrianglePlane& plane, int row, int colLo, int colHi, double limit, double* worst,
                              uint32_t* violation) const {
  const double y = grid_.ys[row];
  const double* xs = grid_.xs.data();
  const float* zr = grid_.z.data() + std::size_t(row) * grid_.width;
  // NaN heights (nodata) never count: the comparisons are false.
  const double d = rowMaxPlaneDeviation(xs, zr, colLo, colHi, plane, y);
  pixelChecks_ += colHi - colLo + 1;
  *worst = d > *worst ? d : *worst;
  if (d <= limit) return true;
  for (int col = colLo; col <= colHi; ++col)
    if (std::fabs(plane.at(xs[col], y) - zr[col]) > limit) {
      *violation = uint32_t(std::size_t(row) * grid_.width + col);
      break;
    }
  return false;
}

TriangleScan VerticalCheck::scan(const Vec3& a, const Vec3& b, const Vec3& c, double limit) const {
  const TrianglePlane plane = planeOf(a, b, c);
  TriangleScan s;
  s.within = forEachPixelRowInTriangle(grid_, frame_, a, b, c, [&](int row, int colLo, int colHi) {
    return rowWithin(plane, row, colLo, colHi, limit, &s.worst, &s.violation);
  });
  return s;
}

const VerticalCheck::BlockPlane& VerticalCheck::blockPlane(int bx, int by) const {
  BlockPlane& bp = blocks_[std::size_t(by) * blocksX_ + bx];
  if (bp.computed) return bp;
  bp.computed = true;
  const int i0 = bx * kBlock, j0 = by * kBlock;
  const int i1 = std::min(i0 + kBlock, grid_.width), j1 = std::min(j0 + kBlock, grid_.height);
  bp.x0 = grid_.xs[i0];
  bp.y0 = grid_.ys[j0];
  // Normal equations of the plane fit in (x - x0, y - y0).
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      const float z = grid_.at(i, j);
      if (std::isnan(z)) continue;
      const double x = grid_.xs[i] - bp.x0, y = grid_.ys[j] - bp.y0;
      n += 1, sx += x, sy += y, sz += z, sxx += x * x, sxy += x * y, syy += y * y, sxz += x * z, syz += y * z;
    }
  if (n == 0) {
    bp.residual = -1;
    return bp;
  }
  bp.z0 = sz / n;
  // Centred: solve [cxx cxy; cxy cyy] g = [cxz; cyz]; singular -> flat.
  const double cxx = sxx - sx * sx / n, cxy = sxy - sx * sy / n, cyy = syy - sy * sy / n;
  const double cxz = sxz - sx * sz / n, cyz = syz - sy * sz / n;
  const double det = cxx * cyy - cxy * cxy;
  if (det > 1e-12 * (cxx * cyy + 1e-30)) {
    bp.gx = (cxz * cyy - cyz * cxy) / det;
    bp.gy = (cyz * cxx - cxz * cxy) / det;
  }
  bp.z0 = (sz - bp.gx * sx - bp.gy * sy) / n;
  double r = 0;
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      const float z = grid_.at(i, j);
      if (std::isnan(z)) continue;
      r = std::max(r, std::fabs(bp.z0 + bp.gx * (grid_.xs[i] - bp.x0) + bp.gy * (grid_.ys[j] - bp.y0) - z));
    }
  bp.residual = r;
  return bp;
}

// A block whose four corner pixel centres are inside the triangle is
// cleared without visiting its pixels when the bound |plane - block plane|
// at its corners (a linear function: its maximum over the block is at a
// corner) plus the block's residual is within the limit; every other pixel
// is interpolated.
bool VerticalCheck::within(const Vec3& a, const Vec3& b, const Vec3& c, double limit, uint32_t* violation) const {
  *violation = kNoIndex;
  const TrianglePlane plane = planeOf(a, b, c);
  double worst = 0;
  auto rows = [&](int row, int colLo, int colHi) { return rowWithin(plane, row, colLo, colHi, limit, &worst, violation); };
  const double xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
  const double ymin = std::min({a.y, b.y, c.y}), ymax = std::max({a.y, b.y, c.y});
  const int bi0 = std::max(0, int(std::floor((xmin - frame_.x0) / frame_.dx)) / kBlock);
  const int bi1 = std::min(blocksX_ - 1, int(std::ceil((xmax - frame_.x0) / frame_.dx)) / kBlock);
  const int bj0 = std::max(0, int(std::floor((frame_.y0 - ymax) / frame_.dy)) / kBlock);
  const int bj1 = std::min(blocksY_ - 1, int(std::ceil((frame_.y0 - ymin) / frame_.dy)) / kBlock);
  if (blocks_.empty() || bi1 - bi0 < kMinBlockSpan || bj1 - bj0 < kMinBlockSpan)
    return forEachPixelRowInTriangle(grid_, frame_, a, b, c, rows);
  const int nbx = bi1 - bi0 + 1;
  clearScratch_.assign(std::size_t(nbx) * (bj1 - bj0 + 1), 0);
  auto inside = [&](double x, double y) {
    const Vec3 p{x, y, 0};
    // The rasteriser's closed test with its tolerance shrunk to 0 (a
    // corner exactly on an edge is inside both ways).
    const double s0 = orient2d(a, b, p), s1 = orient2d(b, c, p), s2 = orient2d(c, a, p);
    return s0 >= 0 && s1 >= 0 && s2 >= 0;
  };
  bool anyClear = false;
  for (int bj = bj0; bj <= bj1; ++bj)
    for (int bi = bi0; bi <= bi1; ++bi) {
      const int i0 = bi * kBlock, j0 = bj * kBlock;
      const int i1 = std::min(i0 + kBlock, grid_.width) - 1, j1 = std::min(j0 + kBlock, grid_.height) - 1;
      const double bx[2] = {grid_.xs[i0], grid_.xs[i1]}, by[2] = {grid_.ys[j0], grid_.ys[j1]};
      bool in = true;
      for (int k = 0; k < 4 && in; ++k) in = inside(bx[k & 1], by[k >> 1]);
      if (!in) continue;
      const BlockPlane& bp = blockPlane(bi, bj);
      double dev = 0;
      for (int k = 0; k < 4; ++k) {
        const double x = bx[k & 1], y = by[k >> 1];
        dev = std::max(dev, std::fabs(plane.at(x, y) - (bp.z0 + bp.gx * (x - bp.x0) + bp.gy * (y - bp.y0))));
      }
      if (bp.residual < 0 || dev + bp.residual + kBoundMargin <= limit) {
        clearScratch_[std::size_t(bj - bj0) * nbx + (bi - bi0)] = 1;
        anyClear = true;
      }
    }
  if (!anyClear) return forEachPixelRowInTriangle(grid_, frame_, a, b, c, rows);
  return forEachPixelRowInTriangle(grid_, frame_, a, b, c, [&](int row, int colLo, int colHi) {
    const int bj = row / kBlock;
    if (bj < bj0 || bj > bj1) return rows(row, colLo, colHi);
    const uint8_t* clear = clearScratch_.data() + std::size_t(bj - bj0) * nbx;
    // Cleared blocks are skipped; the other stretches of the span are scanned.
    for (int col = colLo; col <= colHi;) {
      const int bi = col / kBlock;
      const int end = std::min(colHi, bi * kBlock + kBlock - 1);
      if (bi < bi0 || bi > bi1 || !clear[bi - bi0]) {
        if (!rows(row, col, end)) return false;
      }
      col = end + 1;
    }
    return true;
  });
}

CollapseCheck::CollapseCheck(const TileTopology& topology, const VerticalCheck& check, double minHeight)
    : topology_(topology), check_(check), minHeight_(minHeight), witness_(topology.ownPixels()) {}

bool CollapseCheck::staysValid(const CollapsePlan& p) const {
  return topology_.forEachNewTriangle(p, unchangedWithinBound_, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    return hasMinHeight(a, b, c, minHeight_);
  });
}

bool CollapseCheck::refusedByWitness(const CollapsePlan& p, double bound) const {
  if (bound == std::numeric_limits<double>::infinity()) return false;
  const double limit = bound - kBoundMargin;
  const HeightGrid& g = check_.grid();
  auto refusedBy = [&](uint32_t w) {
    if (w == kNoIndex) return false;
    const int col = int(w % uint32_t(g.width)), row = int(w / uint32_t(g.width));
    const Vec3 q{g.xs[col], g.ys[row], 0};
    const double z = g.z[w];
    return !topology_.forEachNewTriangle(p, unchangedWithinBound_, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
      // All three sides, not the first failing one: which side a pixel is
      // off is data-dependent, one branch per triangle instead of up to
      // three mispredicted ones.
      if (!((orient2d(a, b, q) >= 0) & (orient2d(b, c, q) >= 0) & (orient2d(c, a, q) >= 0))) return true;
      return !(std::fabs(planeOf(a, b, c).at(q.x, q.y) - z) > limit);
    });
  };
  const uint32_t w = witness_[p.removed], own = topology_.ownPixel(p.removed), other = witness_[p.kept];
  const uint32_t keptOwn = p.pos == topology_.position(p.kept) ? kNoIndex : topology_.ownPixel(p.kept);
  if (refusedBy(w) || (own != w && refusedBy(own)) || (other != w && other != own && refusedBy(other)) ||
      (keptOwn != w && keptOwn != own && keptOwn != other && refusedBy(keptOwn))) {
    ++witnessRejects_;
    return true;
  }
  return false;
}

bool CollapseCheck::pixelsWithin(const CollapsePlan& p, double bound) {
  if (bound == std::numeric_limits<double>::infinity()) return true;
  const double limit = bound - kBoundMargin;
  bySize_.clear();
  topology_.forEachNewTriangle(p, unchangedWithinBound_, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    bySize_.push_back({orient2d(a, b, c), &b, &c});
    return true;
  });
  // Insertion sort, stable (the fan's order among equal areas): fans are small.
  for (std::size_t i = 1; i < bySize_.size(); ++i)
    for (std::size_t j = i; j > 0 && bySize_[j].area2 < bySize_[j - 1].area2; --j) std::swap(bySize_[j], bySize_[j - 1]);
  for (const SizedTriangle& t : bySize_) {
    uint32_t violation;
    if (!check_.within(p.pos, *t.u, *t.w, limit, &violation)) {
      witness_[p.removed] = violation;
      return false;
    }
  }
  return true;
}

}  // namespace landmesh
