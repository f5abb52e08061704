#include "landmesh/simplify/tile_topology.hpp"

#include <algorithm>
#include <cmath>

#include "landmesh/core/triangle_raster.hpp"

namespace landmesh {

using enum VertexKind;
using topology_detail::cornerOf;
using topology_detail::hasCorner;

namespace {

// The open ends of a vertex's fan, from the corners after (nexts) and
// before (prevs) it in each of its triangles, pairwise (fans are small): a
// next that is no prev ends a boundary edge leaving the vertex (outEnd), a
// prev that is no next one entering it (inEnd), the last of each in fan
// order; count is how many (0: a closed fan).
struct FanEnds {
  uint32_t outEnd = kNoIndex, inEnd = kNoIndex;
  int count = 0;
};
FanEnds fanEnds(const std::vector<uint32_t>& nexts, const std::vector<uint32_t>& prevs) {
  FanEnds e;
  const std::size_t d = nexts.size();
  for (std::size_t i = 0; i < d; ++i) {
    bool nextIsPrev = false, prevIsNext = false;
    for (std::size_t j = 0; j < d; ++j) {
      nextIsPrev |= nexts[i] == prevs[j];
      prevIsNext |= prevs[i] == nexts[j];
    }
    if (!nextIsPrev) e.outEnd = nexts[i], ++e.count;
    if (!prevIsNext) e.inEnd = prevs[i], ++e.count;
  }
  return e;
}

}  // namespace

void TileTopology::VertexTriangles::build(const std::vector<Tri>& tris, std::size_t vertices) {
  cnt_.assign(vertices, 0);
  for (const Tri& t : tris)
    for (uint32_t v : t.v) ++cnt_[v];
  off_.assign(vertices, 0);
  cap_.assign(vertices, 0);
  uint32_t o = 0;
  for (std::size_t v = 0; v < vertices; ++v) {
    off_[v] = o;
    cap_[v] = cnt_[v] + 2;
    o += cap_[v];
    cnt_[v] = 0;
  }
  pool_.assign(o, kNoIndex);
  pool_.reserve(static_cast<std::size_t>(o) * 2);
  for (uint32_t t = 0; t < tris.size(); ++t)
    for (uint32_t v : tris[t].v) pool_[off_[v] + cnt_[v]++] = t;
}

void TileTopology::VertexTriangles::assign(uint32_t v, const std::vector<uint32_t>& list) {
  const uint32_t n = static_cast<uint32_t>(list.size());
  if (n > cap_[v]) {
    off_[v] = static_cast<uint32_t>(pool_.size());
    cap_[v] = n * 2;
    pool_.resize(pool_.size() + cap_[v], kNoIndex);
  }
  std::copy(list.begin(), list.end(), pool_.begin() + off_[v]);
  cnt_[v] = n;
}

TileTopology::TileTopology(const HeightGrid& grid, TileMesh mesh, const TopologyRules& rules)
    : grid_(grid), rules_(rules), mesh_(std::move(mesh)) {
  const std::size_t n = mesh_.positions.size(), nt = mesh_.triangles.size();
  aliveTriangles_ = static_cast<int64_t>(nt);
  triAlive_.assign(nt, 1);
  for (uint32_t t = 0; t < nt; ++t) count(t, +1);
  triStamp_.assign(nt, 0);
  vertexChangedAt_.assign(n, 1);
  version_.assign(n, 0);
  const GridFrame frame = GridFrame::of(grid_);
  ownPixel_.assign(n, kNoIndex);
  for (uint32_t v = 0; v < n; ++v) {
    const Vec3& p = mesh_.positions[v];
    const int col = firstColumnAtLeast(grid_, frame, p.x), row = firstRowAtMost(grid_, frame, p.y);
    if (col < grid_.width && row < grid_.height && grid_.xs[col] == p.x && grid_.ys[row] == p.y)
      ownPixel_[v] = uint32_t(grid_.index(col, row));
  }
  vt_.build(mesh_.triangles, n);
  evenLattice_ = evenlySpacedCentres(grid_);
  classifyVertices();
}

int TileTopology::countWeight(uint32_t t) const {
  if (!rules_.countInRegion) return 1;
  const Rect& r = rules_.region;
  int inside = 0, outside = 0;
  for (uint32_t v : mesh_.triangles[t].v) {
    const Vec3& p = mesh_.positions[v];
    if (p.x > r.xmin && p.x < r.xmax && p.y > r.ymin && p.y < r.ymax) ++inside;
    else if (p.x < r.xmin || p.x > r.xmax || p.y < r.ymin || p.y > r.ymax) ++outside;
  }
  if (outside == 0) return 1;
  if (inside == 0) return 0;
  return kCrossingTriangleWeight;
}

// The corners after and before v in each of its triangles, in fan order.
void TileTopology::fanCorners(uint32_t v, std::vector<uint32_t>* nexts, std::vector<uint32_t>* prevs) const {
  nexts->clear();
  prevs->clear();
  for (uint32_t t : vt_.of(v)) {
    const Tri& tr = mesh_.triangles[t];
    const int k = cornerOf(tr, v);
    nexts->push_back(tr.v[(k + 1) % 3]);
    prevs->push_back(tr.v[(k + 2) % 3]);
  }
}

// Interior vertices (closed fan) are free; a boundary vertex may slide along
// the window border only if its two boundary edges both lie on that border
// line and it is not a corner; a manifold boundary vertex off the border
// lines is on a hole outline (mayRemoveOnto decides, from the outline as it
// is then); every other vertex is locked.
void TileTopology::classifyVertices() {
  const std::size_t n = mesh_.positions.size();
  kind_.assign(n, kLocked);
  const double xw = grid_.xs.front(), xe = grid_.xs.back(), yn = grid_.ys.front(), ys = grid_.ys.back();
  std::vector<uint32_t>& nexts = nextsScratch_;
  std::vector<uint32_t>& prevs = prevsScratch_;
  for (uint32_t v = 0; v < n; ++v) {
    if (vt_.of(v).empty()) continue;
    fanCorners(v, &nexts, &prevs);
    // A repeated next or prev: a non-manifold vertex (pairwise: fans are small).
    const std::size_t d = nexts.size();
    bool repeated = false;
    for (std::size_t i = 0; i < d; ++i)
      for (std::size_t j = i + 1; j < d; ++j) repeated |= (nexts[i] == nexts[j]) | (prevs[i] == prevs[j]);
    if (repeated) continue;
    const FanEnds ends = fanEnds(nexts, prevs);  // boundary edges v -> outEnd, inEnd -> v
    if (ends.count == 0) {
      kind_[v] = kFree;
      continue;
    }
    if (ends.count != 2 || ends.outEnd == kNoIndex || ends.inEnd == kNoIndex || !rules_.bordersSlide) continue;
    const Vec3& p = mesh_.positions[v];
    const Vec3& po = mesh_.positions[ends.outEnd];
    const Vec3& pi = mesh_.positions[ends.inEnd];
    const bool onX = p.x == xw || p.x == xe, onY = p.y == yn || p.y == ys;
    if (!onX && !onY) {
      kind_[v] = kHoleLine;
      continue;
    }
    if (onX && onY) continue;  // corner
    if (onX && po.x == p.x && pi.x == p.x) kind_[v] = kBorderX;
    if (onY && po.y == p.y && pi.y == p.y) kind_[v] = kBorderY;
  }
}

// A free vertex has a closed manifold fan (kept so by the link condition):
// its neighbours are exactly the "next" vertices of its triangles.
void TileTopology::ringOf(uint32_t v, std::vector<uint32_t>& out) const {
  out.clear();
  const bool closed = kind_[v] == kFree;
  for (uint32_t t : vt_.of(v)) {
    const Tri& tr = mesh_.triangles[t];
    const int k = cornerOf(tr, v);
    out.push_back(tr.v[(k + 1) % 3]);
    if (!closed) out.push_back(tr.v[(k + 2) % 3]);
  }
  if (closed) return;
  std::size_t m = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    bool seen = false;
    for (std::size_t j = 0; j < m && !seen; ++j) seen = out[j] == out[i];
    if (!seen) out[m++] = out[i];
  }
  out.resize(m);
}

int TileTopology::sharedTriangles(uint32_t a, uint32_t b) const {
  int n = 0;
  for (uint32_t t : vt_.of(a)) n += hasCorner(mesh_.triangles[t], b);
  return n;
}

bool TileTopology::linkConditionHolds(uint32_t a, uint32_t b) {
  ringOf(a, ringA_);
  ringOf(b, ringB_);
  int common = 0;
  for (uint32_t x : ringA_)
    for (uint32_t y : ringB_) common += x == y;
  return common == sharedTriangles(a, b);
}

bool TileTopology::mayRemoveOnto(uint32_t r, uint32_t k, int shared) const {
  if (shared < 1 || kind_[k] == kDead) return false;
  switch (kind_[r]) {
    case kFree: return true;
    case kBorderX:
      return shared == 1 && (kind_[k] == kBorderX || kind_[k] == kLocked) &&
             mesh_.positions[k].x == mesh_.positions[r].x;
    case kBorderY:
      return shared == 1 && (kind_[k] == kBorderY || kind_[k] == kLocked) &&
             mesh_.positions[k].y == mesh_.positions[r].y;
    case kHoleLine: return shared == 1 && mayShortenOutline(r, k);
    default: return false;
  }
}

// Hole outline vertex r, outline edge (r, k), j its other outline
// neighbour: removing r onto k replaces the outline edges (j, r), (r, k) by
// (j, k), and the footprint changes by the triangle (j, r, k). Allowed when
// that changes no covered pixel centre:
// - r lies on the segment from j to k (the outline runs straight through
//   r): the footprint stays exactly the same;
// - or the outline turns right at r (walking it with the mesh on the left:
//   a corner bent into the hole) and the triangle (j, r, k) holds no pixel
//   centre but its three corners (twice its area is 1 on the lattice, Pick's
//   theorem): the mesh then grows over that triangle, inside the hole,
//   covering no nodata centre; r's own centre stays covered (it becomes an
//   interior point). Nothing can overlap: every boundary vertex stands on a
//   pixel centre (outline and border vertices are only ever removed, never
//   moved), so none lies inside the triangle, and a boundary edge entering
//   it would have to cross (j, r) or (r, k). The new edge stays within
//   sqrt(2) pixels of a nodata centre, as every outline edge of the grid
//   mesh does.
// Decided on the pixel lattice (exact integers); never where the centres are
// unevenly spaced (a clipped last block when sampling), where lattice and
// raster frame disagree.
bool TileTopology::mayShortenOutline(uint32_t r, uint32_t k) const {
  // r's fan is an open chain: its ends are the vertex after r on the
  // boundary edge leaving r and the one before r on the edge entering r.
  fanCorners(r, &nextsScratch_, &prevsScratch_);
  const FanEnds e = fanEnds(nextsScratch_, prevsScratch_);
  const uint32_t outEnd = e.outEnd, inEnd = e.inEnd;
  if (!evenLattice_ || e.count != 2 || outEnd == kNoIndex || inEnd == kNoIndex || outEnd == inEnd) return false;
  if (k != outEnd && k != inEnd) return false;
  const uint32_t pi = ownPixel_[inEnd], pr = ownPixel_[r], po = ownPixel_[outEnd];
  if (pi == kNoIndex || pr == kNoIndex || po == kNoIndex) return false;
  // Lattice coordinates with y pointing north (rows run south), so that
  // orientations agree with the raster frame's.
  const int64_t w = grid_.width;
  const int64_t ix = pi % w, iy = -int64_t(pi / w), rx = pr % w, ry = -int64_t(pr / w), ox = po % w,
                oy = -int64_t(po / w);
  const int64_t turn = (rx - ix) * (oy - ry) - (ry - iy) * (ox - rx);  // > 0: left, < 0: right
  const int64_t dot = (rx - ix) * (ox - rx) + (ry - iy) * (oy - ry);
  if (turn == 0) return dot > 0;
  if (!rules_.cutHoleCorners || turn != -1) return false;
  const Rect& area = rules_.cutHoleCornersInside;
  for (uint32_t v : {inEnd, r, outEnd}) {
    const Vec3& p = mesh_.positions[v];
    if (!(p.x > area.xmin && p.x < area.xmax && p.y > area.ymin && p.y < area.ymax)) return false;
  }
  return true;
}

void TileTopology::gatherFan(const CollapsePlan& p) const {
  fan_.removed = p.removed;
  fan_.kept = p.kept;
  fan_.epoch = epoch_;
  fan_.tris.clear();
  fan_.removedSide = 0;
  for (int side = 0; side < 2; ++side) {
    const uint32_t self = side == 0 ? p.removed : p.kept;
    const uint32_t other = side == 0 ? p.kept : p.removed;
    for (uint32_t t : vt_.of(self)) {
      const Tri& tr = mesh_.triangles[t];
      if (hasCorner(tr, other)) continue;
      const int k = cornerOf(tr, self);
      fan_.tris.push_back({mesh_.positions[tr.v[(k + 1) % 3]], mesh_.positions[tr.v[(k + 2) % 3]]});
    }
    if (side == 0) fan_.removedSide = fan_.tris.size();
  }
}

void TileTopology::collapse(const CollapsePlan& p, std::vector<uint32_t>* changed) {
  const uint32_t r = p.removed, k = p.kept;
  ++epoch_;
  if (rules_.countInRegion) {
    for (uint32_t t : vt_.of(k)) count(t, -1);
    for (uint32_t t : vt_.of(r))
      if (!hasCorner(mesh_.triangles[t], k)) count(t, -1);
  }
  listScratch_.clear();
  for (uint32_t t : vt_.of(k)) {
    if (hasCorner(mesh_.triangles[t], r)) {
      triAlive_[t] = 0;
      --aliveTriangles_;
    } else {
      listScratch_.push_back(t);
    }
  }
  for (uint32_t t : vt_.of(r)) {
    if (!triAlive_[t]) continue;
    for (uint32_t& v : mesh_.triangles[t].v)
      if (v == r) v = k;
    listScratch_.push_back(t);
  }
  // The triangles that died are still listed by the apices of the edge.
  ringOf(k, ringC_);  // from the old list of k: the apices are in it
  vt_.assign(k, listScratch_);
  for (uint32_t t : listScratch_) noteChanged(t);
  for (uint32_t w : ringC_) {
    if (w == r) continue;
    bool stale = false;
    for (uint32_t t : vt_.of(w)) stale |= !triAlive_[t];
    if (!stale) continue;
    ringB_.clear();
    for (uint32_t t : vt_.of(w))
      if (triAlive_[t]) ringB_.push_back(t);
    vt_.assign(w, ringB_);
  }
  mesh_.positions[k] = p.pos;
  if (rules_.countInRegion)
    for (uint32_t t : listScratch_) count(t, +1);
  else
    counted_ = aliveTriangles_;
  kind_[r] = kDead;
  vt_.assign(r, {});
  ++version_[k];
  ++version_[r];
  if (changed) *changed = listScratch_;
}

bool TileTopology::acrossEdge(uint32_t t1, uint32_t a, uint32_t b, uint32_t* t2, uint32_t* d) const {
  *t2 = kNoIndex;
  int onEdge = 0;
  for (uint32_t t : vt_.of(a)) {
    if (t == t1 || !triAlive_[t]) continue;
    const Tri& tr = mesh_.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tr.v[k] == b) {
        ++onEdge;
        if (tr.v[(k + 1) % 3] == a) *t2 = t, *d = tr.v[(k + 2) % 3];
      }
  }
  return onEdge == 1 && *t2 != kNoIndex;
}

bool TileTopology::hasEdge(uint32_t a, uint32_t b) const {
  bool exists = false;
  for (uint32_t t : vt_.of(a)) exists |= hasCorner(mesh_.triangles[t], b);
  return exists;
}

void TileTopology::flip(uint32_t t1, uint32_t t2, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  ++epoch_;
  if (rules_.countInRegion) count(t1, -1), count(t2, -1);
  mesh_.triangles[t1] = {{a, d, c}};
  mesh_.triangles[t2] = {{d, b, c}};
  if (rules_.countInRegion) count(t1, +1), count(t2, +1);
  noteChanged(t1);
  noteChanged(t2);
  auto relist = [&](uint32_t v, uint32_t drop, uint32_t add) {
    listScratch_.clear();
    for (uint32_t t : vt_.of(v))
      if (t != drop) listScratch_.push_back(t);
    if (add != kNoIndex) listScratch_.push_back(add);
    vt_.assign(v, listScratch_);
  };
  relist(a, t2, kNoIndex);
  relist(b, t1, kNoIndex);
  relist(c, kNoIndex, t2);
  relist(d, kNoIndex, t1);
  for (uint32_t v : {a, b, c, d}) ++version_[v];
}

TileMesh TileTopology::compact(std::vector<uint32_t>* oldIndex) const {
  TileMesh out;
  const std::size_t n = mesh_.positions.size();
  std::vector<uint32_t> newIndex(n, kNoIndex);
  for (uint32_t t = 0; t < mesh_.triangles.size(); ++t)
    if (triAlive_[t])
      for (uint32_t v : mesh_.triangles[t].v) newIndex[v] = 0;
  oldIndex->clear();
  for (uint32_t v = 0; v < n; ++v) {
    if (newIndex[v] == kNoIndex) continue;
    newIndex[v] = static_cast<uint32_t>(out.positions.size());
    out.positions.push_back(mesh_.positions[v]);
    if (mesh_.hasColors()) out.colors.push_back(mesh_.colors[v]);
    oldIndex->push_back(v);
  }
  for (uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
    if (!triAlive_[t]) continue;
    const Tri& tr = mesh_.triangles[t];
    out.triangles.push_back({{newIndex[tr.v[0]], newIndex[tr.v[1]], newIndex[tr.v[2]]}});
  }
  return out;
}

}  // namespace landmesh
