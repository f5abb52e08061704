// Error-driven edge flips of step 3 (Lawson-style, on the vertical error
// instead of the Delaunay criterion): an interior edge (a, b) whose two
// triangles form a convex quadrilateral (a, d, b, c) is replaced by (c, d)
// when that does not raise the largest vertical error over the
// quadrilateral's pixels. The vertex set, the footprint and every other
// triangle stay, and no new error exceeds the old one, so every bound the
// mesh met still holds. The fans a half-edge collapse leaves behind (long
// slivers across walls) become triangulations on which more collapses pass:
// the collapse heap runs again from the flipped vertices.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "landmesh/simplify/tile_topology.hpp"
#include "landmesh/simplify/vertical_check.hpp"

namespace landmesh {

class EdgeFlips {
 public:
  // minHeight: as CollapseCheck's (no flip makes a thinner triangle).
  EdgeFlips(TileTopology& topology, const VerticalCheck& check, double minHeight);

  // One pass over the live triangles in index order (deterministic); returns
  // the number of flips. Equal errors flip too: most useful flips move a
  // sliver off the pixel that sets the maximum elsewhere in the
  // quadrilateral; a pass visits every edge once, so flips back and forth
  // are bounded by the number of passes.
  int64_t pass();
  // The vertices of every flipped quadrilateral since the last clear.
  const std::vector<uint8_t>& flippedVertices() const { return flipped_; }
  void clearFlipped() { std::fill(flipped_.begin(), flipped_.end(), 0); }

 private:
  bool tryFlip(uint32_t t1, int e);
  // The largest error of live triangle t with corners (x, y, z) (the
  // rotation the first caller gave: the plane's rounding follows it),
  // cached while stamp(t) stays.
  double errorOf(uint32_t t, const Vec3& x, const Vec3& y, const Vec3& z);

  TileTopology& topology_;
  const VerticalCheck& check_;
  double minHeight_;
  std::vector<uint8_t> flipped_;
  struct CachedError {
    double max = -1;  // < 0: unknown
    uint32_t stamp = 0;
  };
  std::vector<CachedError> error_;
  // Refusals that only depend on the two triangles: refused again while
  // neither changed. Per triangle edge, 3 t + e.
  struct Refusal {
    uint32_t t2 = kNoIndex, stamp1 = 0, stamp2 = 0;
  };
  std::vector<Refusal> refusals_;
  // A triangle none of whose corners saw a triangle change since its last
  // visit is skipped: every edge of it would be refused again as it was
  // (the refusals above, locked corners, an edge whose other side or
  // diagonal is as it was), without a side effect.
  std::vector<uint64_t> visitedAt_;
};

}  // namespace landmesh
