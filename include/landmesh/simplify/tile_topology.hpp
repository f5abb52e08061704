// The simplifier's working mesh (step 3): a tile window's triangle mesh with
// its adjacency, the rules of which vertex may go where, and the two changes
// the simplifier makes to it, the half-edge collapse and the edge flip.
// Everything the collapse heap, the flips, the bucket queue and the height
// refit know about the mesh goes through this class.
//
// The rules keep the window's outline and holes: window-border vertices only
// collapse along their border line onto a neighbour on the same line (so x
// or y stays bitwise the same); a hole-outline vertex only goes where the
// outline runs straight through it, or where it cuts a corner bent into the
// hole off over a triangle without pixel centres (decided on the pixel
// lattice); corners, the other boundary vertices and non-manifold vertices
// are locked. The covered pixel centres therefore never change.
//
// Frame and units: the raster frame of core/mesh.hpp (metres).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

inline constexpr uint32_t kNoIndex = std::numeric_limits<uint32_t>::max();

// How a vertex may move.
enum class VertexKind : uint8_t {
  kFree,      // interior vertex (closed fan): may be removed onto any neighbour, or moved
  kBorderX,   // on the west or east window border: may be removed onto a border neighbour with the same x
  kBorderY,   // on the north or south window border: the same with y
  kHoleLine,  // on a hole outline, off the window border: may be removed onto an outline neighbour
              // where the outline runs straight through it or, at a corner bent into the hole,
              // where cutting the corner off covers no pixel centre
  kLocked,    // window corner, other boundary vertices, non-manifold, unreferenced: never removed, never moved
  kDead,      // removed by a collapse
};

// One candidate contraction: `removed` disappears, `kept` moves to `pos`.
struct CollapsePlan {
  uint32_t removed = kNoIndex, kept = kNoIndex;
  Vec3 pos;
  double cost = std::numeric_limits<double>::infinity();
  bool valid() const { return removed != kNoIndex; }
};

struct TopologyRules {
  // SimplifyOptions::bordersSlide, cutHoleCorners, cutHoleCornersInside.
  bool bordersSlide = true;
  bool cutHoleCorners = true;
  Rect cutHoleCornersInside;
  // When set, countedTriangles() estimates what a cut to this rectangle
  // keeps (SimplifyOptions::ratioRegion); else it is the live triangle count.
  bool countInRegion = false;
  Rect region;
};

// A triangle seen from a ratio region's cut (SimplifyOptions::ratioRegion)
// counts 1 inside the closed rectangle, 0 outside, and this much when it has
// corners on both sides: the cut keeps one or two pieces of it, and the
// stitching splits those again at the neighbour's seam points.
inline constexpr int kCrossingTriangleWeight = 3;

class TileTopology {
 public:
  // `mesh` over the window `grid` (its vertices at pixel centres or not;
  // counter-clockwise triangles). Classifies every vertex by `rules`.
  TileTopology(const HeightGrid& grid, TileMesh mesh, const TopologyRules& rules);

  std::size_t vertexCount() const { return mesh_.positions.size(); }
  std::size_t triangleCount() const { return mesh_.triangles.size(); }  // dead ones included
  const Vec3& position(uint32_t v) const { return mesh_.positions[v]; }
  const Tri& triangle(uint32_t t) const { return mesh_.triangles[t]; }
  bool alive(uint32_t t) const { return triAlive_[t] != 0; }
  VertexKind kind(uint32_t v) const { return kind_[v]; }
  // The live triangles around v (none once v is dead).
  std::span<const uint32_t> trianglesOf(uint32_t v) const { return vt_.of(v); }
  int64_t aliveTriangles() const { return aliveTriangles_; }
  // The live triangles weighted as TopologyRules::countInRegion says.
  int64_t countedTriangles() const { return counted_; }
  // The pixel (grid index) v stands on exactly, or kNoIndex.
  uint32_t ownPixel(uint32_t v) const { return ownPixel_[v]; }
  const std::vector<uint32_t>& ownPixels() const { return ownPixel_; }
  const HeightGrid& grid() const { return grid_; }
  // On one of the window's four border lines (the outermost pixel centres).
  bool onWindowBorder(const Vec3& p) const {
    return p.x == grid_.xs.front() || p.x == grid_.xs.back() || p.y == grid_.ys.front() || p.y == grid_.ys.back();
  }

  // The neighbours of v, unsorted, each once.
  void ringOf(uint32_t v, std::vector<uint32_t>& out) const;
  // The live triangles on edge (a, b).
  int sharedTriangles(uint32_t a, uint32_t b) const;
  // Whether contracting (a, b) keeps the mesh manifold without duplicate
  // triangles: the common neighbours of a and b are exactly the apices of
  // the triangles on the edge.
  bool linkConditionHolds(uint32_t a, uint32_t b);
  // The border rules: may r be removed onto its neighbour k, `shared` the
  // triangles on edge (r, k) (1: a boundary edge)?
  bool mayRemoveOnto(uint32_t r, uint32_t k, int shared) const;

  // Calls f(pos, u, w) for every triangle the plan changes, as it would be
  // after the collapse (counter-clockwise; the triangles on the edge vanish
  // and are skipped); stops and returns false when f does. With
  // skipUnchangedRemovedSide, a plan placed on the removed vertex skips the
  // triangles around it (their corners stay: the caller knows they meet
  // what it tests). The plans of one edge share the gathered corners.
  template <class F>
  bool forEachNewTriangle(const CollapsePlan& p, bool skipUnchangedRemovedSide, F&& f) const;

  // The collapse: p.removed goes, p.kept moves to p.pos, the triangles on
  // the edge die. The caller has checked the link condition, the border
  // rules and that no triangle flips. `changed` gets the live triangles
  // whose corners moved or changed.
  void collapse(const CollapsePlan& p, std::vector<uint32_t>* changed = nullptr);

  // The edge flip of the interior edge (a, b) shared by t1 = (a, b, c) and
  // t2 = (b, a, d): t1 becomes (a, d, c), t2 (d, b, c). The caller has
  // checked that the quadrilateral is convex enough (no sliver) and that
  // (c, d) is no edge yet.
  void flip(uint32_t t1, uint32_t t2, uint32_t a, uint32_t b, uint32_t c, uint32_t d);
  // The triangle t2 = (b, a, d) across edge (a, b) of t1, when that edge is
  // interior and manifold (exactly one other live triangle on it).
  bool acrossEdge(uint32_t t1, uint32_t a, uint32_t b, uint32_t* t2, uint32_t* d) const;
  bool hasEdge(uint32_t a, uint32_t b) const;

  // Moves v vertically (the height refit: x, y and the triangles stay).
  void setHeight(uint32_t v, double z) {
    mesh_.positions[v].z = z;
    ++epoch_;
  }

  // Change stamps. version(v) grows whenever a triangle around v changes;
  // stamp(t) whenever triangle t does. The clock orders changes and the
  // callers' visits: changedAt(v) is the clock of the last change of a
  // triangle around v, tick() advances it.
  uint32_t version(uint32_t v) const { return version_[v]; }
  uint32_t stamp(uint32_t t) const { return triStamp_[t]; }
  uint64_t changedAt(uint32_t v) const { return vertexChangedAt_[v]; }
  uint64_t tick() { return ++clock_; }

  // The live mesh, unused vertices dropped (the rest in their order);
  // (*oldIndex)[i] is the working vertex of result vertex i.
  TileMesh compact(std::vector<uint32_t>* oldIndex) const;

 private:
  void classifyVertices();
  void fanCorners(uint32_t v, std::vector<uint32_t>* nexts, std::vector<uint32_t>* prevs) const;
  bool mayShortenOutline(uint32_t r, uint32_t k) const;
  int countWeight(uint32_t t) const;
  void count(uint32_t t, int sign) { counted_ += sign * countWeight(t); }
  void noteChanged(uint32_t t) {
    ++triStamp_[t];
    const uint64_t now = ++clock_;
    for (uint32_t v : mesh_.triangles[t].v) vertexChangedAt_[v] = now;
  }

  // Vertex -> live triangles, in one flat pool. A vertex whose list
  // outgrows its slot moves to the end of the pool (amortised, no
  // per-collapse allocation once the pool has grown).
  class VertexTriangles {
   public:
    void build(const std::vector<Tri>& tris, std::size_t vertices);
    std::span<const uint32_t> of(uint32_t v) const { return {pool_.data() + off_[v], cnt_[v]}; }
    void assign(uint32_t v, const std::vector<uint32_t>& list);

   private:
    std::vector<uint32_t> pool_, off_, cnt_, cap_;
  };

  // The gathered corners of forEachNewTriangle: the triangle is (pos, u, w).
  struct FanTri {
    Vec3 u, w;
  };
  struct FanCache {
    uint32_t removed = kNoIndex, kept = kNoIndex;
    uint64_t epoch = 0;
    std::size_t removedSide = 0;  // tris[0, removedSide): around `removed`; then around `kept`
    std::vector<FanTri> tris;
  };
  void gatherFan(const CollapsePlan& p) const;

  const HeightGrid& grid_;
  TopologyRules rules_;
  TileMesh mesh_;
  bool evenLattice_ = false;  // evenlySpacedCentres(grid_)
  std::vector<VertexKind> kind_;
  std::vector<uint8_t> triAlive_;
  std::vector<uint32_t> ownPixel_;
  VertexTriangles vt_;
  int64_t aliveTriangles_ = 0, counted_ = 0;
  std::vector<uint32_t> version_, triStamp_;
  std::vector<uint64_t> vertexChangedAt_;
  uint64_t clock_ = 1;
  uint64_t epoch_ = 1;  // changes with every change of triangles or positions (the fan cache)
  mutable FanCache fan_;
  // Scratch (no allocation per collapse once grown).
  mutable std::vector<uint32_t> nextsScratch_, prevsScratch_;
  std::vector<uint32_t> ringA_, ringB_, ringC_, listScratch_;
};

namespace topology_detail {
// Corner tests without branches: which corner a vertex is, or whether it is
// one, is data-dependent in the fan loops, where the short-circuit forms'
// branches were mispredicted.
inline int cornerOf(const Tri& t, uint32_t v) { return (t.v[1] == v) + 2 * (t.v[2] == v); }  // v must be a corner
inline bool hasCorner(const Tri& t, uint32_t v) { return (t.v[0] == v) | (t.v[1] == v) | (t.v[2] == v); }
}  // namespace topology_detail

template <class F>
bool TileTopology::forEachNewTriangle(const CollapsePlan& p, bool skipUnchangedRemovedSide, F&& f) const {
  if (fan_.removed != p.removed || fan_.kept != p.kept || fan_.epoch != epoch_) gatherFan(p);
  const bool keptMoves = !(p.pos == mesh_.positions[p.kept]);
  const std::size_t end = keptMoves ? fan_.tris.size() : fan_.removedSide;
  // Placed on the removed vertex, the kept one moves there and the removed
  // side's triangles keep their corners.
  const std::size_t begin = skipUnchangedRemovedSide && p.pos == mesh_.positions[p.removed] ? fan_.removedSide : 0;
  for (std::size_t i = begin; i < end; ++i)
    if (!f(p.pos, fan_.tris[i].u, fan_.tris[i].w)) return false;
  return true;
}

}  // namespace landmesh
