// The exact vertical-error check of step 3, which makes --max-error a
// guarantee: a collapse (or flip) is made only when every valid pixel
// centre under each triangle it creates is within the bound of that
// triangle's plane. Not an estimate: every such pixel is interpolated
// (core/triangle_raster.hpp, the rasteriser measureVerticalError uses), but
// for blocks of pixels that a large triangle's plane provably clears.
//
// Two layers: VerticalCheck scans one triangle; CollapseCheck decides a
// collapse plan (its new triangles, cheap rejects first).
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/simplify/tile_topology.hpp"

namespace landmesh {

// What a scan of one triangle found.
struct TriangleScan {
  double worst = 0;              // metres: the largest |plane - z| of the pixels scanned
  uint32_t violation = kNoIndex;  // the first pixel (grid index) off by more than the limit
  bool within = true;            // no pixel off by more than the limit
};

class VerticalCheck {
 public:
  explicit VerticalCheck(const HeightGrid& grid);

  // The pixel scan: the valid pixel centres of the closed triangle (a, b,
  // c), counter-clockwise, row by row (forEachPixelRowInTriangle), against
  // its plane. Stops after the first row holding a pixel off by more than
  // `limit` (then `violation` is the first such pixel of that row). Until
  // then `worst` is exact: a scan that stays within gives the triangle's
  // largest error.
  TriangleScan scan(const Vec3& a, const Vec3& b, const Vec3& c, double limit) const;
  // scan(a, b, c, limit).within, faster on large triangles: blocks of
  // kBlock x kBlock pixels that the plane provably clears (a least-squares
  // plane per block and its largest residual) are not visited. `violation`
  // as scan's (or kNoIndex).
  bool within(const Vec3& a, const Vec3& b, const Vec3& c, double limit, uint32_t* violation) const;

  const HeightGrid& grid() const { return grid_; }
  const GridFrame& frame() const { return frame_; }
  int64_t pixelChecks() const { return pixelChecks_; }  // pixel centres interpolated so far

  static constexpr int kBlock = 8;
  // Blocks are only tried in triangles spanning more than this many blocks
  // each way: in smaller ones the tests and the planes cost more than the
  // pixels they save.
  static constexpr int kMinBlockSpan = 16;

 private:
  struct BlockPlane {
    double x0, y0, z0, gx, gy, residual;  // residual < 0: an all-nodata block
    bool computed;
  };
  const BlockPlane& blockPlane(int bx, int by) const;
  // Columns colLo..colHi of one row against the plane: raises *worst to
  // their largest deviation and, when it exceeds limit, sets *violation to
  // the first pixel beyond it and returns false.
  bool rowWithin(const TrianglePlane& plane, int row, int colLo, int colHi, double limit, double* worst,
                 uint32_t* violation) const;

  const HeightGrid& grid_;
  GridFrame frame_;
  int blocksX_ = 0, blocksY_ = 0;
  mutable std::vector<BlockPlane> blocks_;  // computed on first use
  mutable std::vector<uint8_t> clearScratch_;
  mutable int64_t pixelChecks_ = 0;
};

// The checks of a collapse plan against the mesh of a TileTopology: its new
// triangles must keep a minimum height seen from above and meet the
// vertical bound. Remembers, per vertex, the pixel that refused its last
// removal (its witness): retries mostly fail on the same pixel.
class CollapseCheck {
 public:
  // minHeight: metres, the smallest height a triangle may have seen from
  // above (see hasMinHeight).
  CollapseCheck(const TileTopology& topology, const VerticalCheck& check, double minHeight);

  // While every live triangle is known to meet the current bound (and the
  // minimum height), a plan's triangles whose corners stay are not tested
  // again (TileTopology::forEachNewTriangle).
  void setUnchangedWithinBound(bool b) { unchangedWithinBound_ = b; }
  // No new triangle flips or is thinner than the minimum height.
  bool staysValid(const CollapsePlan& p) const;
  // Early rejects: true when one of up to four remembered pixels lies inside
  // a new triangle and off it by more than the bound: the removed vertex's
  // witness, its own pixel (the bulk stage inserted it as the worst of its
  // triangle), the kept vertex's witness and, when the kept vertex moves,
  // its own pixel.
  bool refusedByWitness(const CollapsePlan& p, double bound) const;
  // The full scan of every new triangle, smallest first (a refused plan
  // mostly fails in one of its small triangles, the slivers at a wall; the
  // order changes which violating pixel is found first, never the
  // decision). A failure makes its pixel the removed vertex's witness.
  bool pixelsWithin(const CollapsePlan& p, double bound);
  bool within(const CollapsePlan& p, double bound) { return !refusedByWitness(p, bound) && pixelsWithin(p, bound); }

  int64_t witnessRejects() const { return witnessRejects_; }

 private:
  const TileTopology& topology_;
  const VerticalCheck& check_;
  double minHeight_;
  bool unchangedWithinBound_ = false;
  std::vector<uint32_t> witness_;  // per vertex, or kNoIndex
  struct SizedTriangle {
    double area2;
    const Vec3 *u, *w;
  };
  std::vector<SizedTriangle> bySize_;
  mutable int64_t witnessRejects_ = 0;
};

// The margin (metres) the checks keep below a bound, for the rounding
// between them and measureVerticalError.
inline constexpr double kBoundMargin = 1e-9;

}  // namespace landmesh
