#include "landmesh/simplify/edge_flips.hpp"

#include <algorithm>
#include <limits>

namespace landmesh {

using enum VertexKind;

EdgeFlips::EdgeFlips(TileTopology& topology, const VerticalCheck& check, double minHeight)
    : topology_(topology),
      check_(check),
      minHeight_(minHeight),
      flipped_(topology.vertexCount(), 0),
      error_(topology.triangleCount()),
      refusals_(3 * topology.triangleCount()),
      visitedAt_(topology.triangleCount(), 0) {}

double EdgeFlips::errorOf(uint32_t t, const Vec3& x, const Vec3& y, const Vec3& z) {
  CachedError& c = error_[t];
  if (c.max < 0 || c.stamp != topology_.stamp(t))
    c = {check_.scan(x, y, z, std::numeric_limits<double>::infinity()).worst, topology_.stamp(t)};
  return c.max;
}

int64_t EdgeFlips::pass() {
  int64_t flips = 0;
  const uint32_t nt = static_cast<uint32_t>(topology_.triangleCount());
  for (uint32_t t1 = 0; t1 < nt; ++t1) {
    if (!topology_.alive(t1)) continue;
    const Tri& tr = topology_.triangle(t1);
    const uint64_t seen = visitedAt_[t1];
    if ((topology_.changedAt(tr.v[0]) < seen) & (topology_.changedAt(tr.v[1]) < seen) &
        (topology_.changedAt(tr.v[2]) < seen))
      continue;
    visitedAt_[t1] = topology_.tick();
    for (int e = 0; e < 3; ++e) {
      if (!topology_.alive(t1)) break;
      flips += tryFlip(t1, e);
    }
  }
  return flips;
}

// The flip of edge e of triangle t1 (its corners e, e + 1); only the
// triangle of the pair with the lower index flips (a pass visits each edge
// once).
bool EdgeFlips::tryFlip(uint32_t t1, int e) {
  const Tri tr1 = topology_.triangle(t1);
  const uint32_t a = tr1.v[e], b = tr1.v[(e + 1) % 3], c = tr1.v[(e + 2) % 3];
  if (topology_.kind(a) == kLocked || topology_.kind(b) == kLocked) return false;
  Refusal& refusal = refusals_[3 * std::size_t(t1) + e];
  if (refusal.t2 != kNoIndex && refusal.stamp1 == topology_.stamp(t1) && topology_.alive(refusal.t2) &&
      refusal.stamp2 == topology_.stamp(refusal.t2))
    return false;
  uint32_t t2, d;
  if (!topology_.acrossEdge(t1, a, b, &t2, &d)) return false;
  auto refuse = [&] {
    refusal = {t2, topology_.stamp(t1), topology_.stamp(t2)};
    return false;
  };
  if (t2 < t1 || c == d) return refuse();
  if (topology_.hasEdge(c, d)) return false;
  const Vec3& pa = topology_.position(a);
  const Vec3& pb = topology_.position(b);
  const Vec3& pc = topology_.position(c);
  const Vec3& pd = topology_.position(d);
  if (!hasMinHeight(pa, pd, pc, minHeight_) || !hasMinHeight(pd, pb, pc, minHeight_)) return refuse();
  // The flip may not raise the quadrilateral's largest error.
  const double limit = std::max(errorOf(t1, pa, pb, pc), errorOf(t2, pb, pa, pd));
  const TriangleScan n1 = check_.scan(pa, pd, pc, limit);
  if (!n1.within) return refuse();
  const TriangleScan n2 = check_.scan(pd, pb, pc, limit);
  if (!n2.within) return refuse();
  topology_.flip(t1, t2, a, b, c, d);  // (a, b, c), (b, a, d) -> (a, d, c), (d, b, c)
  error_[t1] = {n1.worst, topology_.stamp(t1)};
  error_[t2] = {n2.worst, topology_.stamp(t2)};
  for (uint32_t v : {a, b, c, d}) flipped_[v] = 1;
  return true;
}

}  // namespace landmesh
