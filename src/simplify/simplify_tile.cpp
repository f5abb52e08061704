// Step 3 of the method: simplification of a tile window's grid mesh.
//
// References:
// - M. Garland, P. S. Heckbert, "Surface Simplification Using Quadric Error
//   Metrics", SIGGRAPH 97: per-vertex quadrics from the adjacent planes,
//   optimal contraction by the 3x3 system, a heap of candidate pairs.
// - M. Garland, P. S. Heckbert, "Simplifying Surfaces with Color and Texture
//   using Quadric Error Metrics", IEEE Visualization 98, and H. Hoppe, "New
//   Quadric Metric for Simplifying Meshes with Appearance Attributes", IEEE
//   Visualization 99: colour joins the error. Here as in Hoppe 99 the colour
//   of a merged vertex is not a free unknown of the position solve: it is
//   the area-weighted mean of the merged colours, and the colour error is
//   the area-weighted sum of squared colour deviations from that mean
//   (kept as moments w, sum w c, sum w |c|^2 per vertex).
// - Liu et al. (the seed paper, section III.C): segment the tile first;
//   vertex pairs of complex objects go to the exact heap, big planar regions
//   go to a bucket-sorted queue with a cheap error that contracts many pairs
//   per pass. Here the bulk stage (greedy insertion, or the RTIN where the
//   centres are unevenly spaced) does that work from the coarse end before
//   the heap; the bucket queue runs only without a bulk stage (small
//   windows).
//
// What is added for a 2.5D tile mesh:
// - every collapse is checked exactly against the DSM pixels under the
//   changed triangles (the vertical maxError guarantee), and against flips
//   and triangles thinner than 1e-4 pixel seen from above;
// - collapses run in stages of growing vertical bound (maxError/4,
//   maxError/2, maxError; or 5 cm doubling upwards in ratio mode) so that small errors go first
//   and, in ratio mode, the maximum error at the target is kept low;
// - window-border vertices only collapse along their border line onto a
//   neighbour on the same line (so x or y stays bitwise the same); a hole
//   outline vertex only goes where it lies on the straight segment between
//   its two outline neighbours, or cuts a corner bent into the hole off over
//   a triangle without pixel centres (decided on the pixel lattice); corners,
//   the other boundary vertices and non-manifold vertices are locked (the
//   covered pixel centres never change).
#include "landmesh/simplify/simplify_tile.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <limits>
#include <span>
#include <vector>

#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/greedy_insertion.hpp"
#include "landmesh/simplify/quad_heap.hpp"
#include "landmesh/simplify/quadric.hpp"
#include "landmesh/simplify/rtin_predecimate.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/simplify/height_refit.hpp"

namespace landmesh {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Corner tests on a triangle without branches: which corner a vertex is, or
// whether it is one, is data-dependent in the fan loops, where the
// short-circuit forms' branches were mispredicted.
int cornerOf(const Tri& t, uint32_t v) { return (t.v[1] == v) + 2 * (t.v[2] == v); }  // v must be a corner
bool hasCorner(const Tri& t, uint32_t v) { return (t.v[0] == v) | (t.v[1] == v) | (t.v[2] == v); }

// The open ends of a vertex's fan, from the corners after (nexts) and
// before (prevs) it in each of its triangles, pairwise (fans are small): a
// next that is no prev ends a boundary edge leaving the vertex (outEnd), a
// prev that is no next one entering it (inEnd), the last of each in fan
// order; count is how many (0: a closed fan).
struct FanEnds {
  uint32_t outEnd = kNone, inEnd = kNone;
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
// Greedy insertion in ratio mode goes on until the triangle target or this
// error (metres: rounding; greedyInsertionMesh refuses bounds under 1e-7).
constexpr double kGreedyRatioFloor = 1e-6;

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// How a vertex may move.
enum Kind : uint8_t {
  kFree,     // interior vertex: may be removed onto any neighbour, or moved
  kBorderX,  // on the west or east window border: may be removed onto a border neighbour with the same x
  kBorderY,  // on the north or south window border: same with y
  kHoleLine, // on a hole outline (away from the window border): may be removed onto an outline
             // neighbour when the outline runs straight through it or, at a corner bent into the
             // hole, when cutting the corner covers no pixel centre (mayShortenOutline)
  kLocked,   // corner, other boundary vertices, non-manifold, unreferenced: never removed, never moved
  kDead,     // removed by a collapse
};

struct ColorMoments {
  double w = 0, s0 = 0, s1 = 0, s2 = 0, ss = 0;
  void add(const ColorMoments& o) { w += o.w; s0 += o.s0; s1 += o.s1; s2 += o.s2; ss += o.ss; }
};

// Area-weighted sum of squared colour deviations from the mean of a + b.
double mergedColorError(const ColorMoments& a, const ColorMoments& b) {
  const double w = a.w + b.w;
  if (w <= 0) return 0;
  const double s0 = a.s0 + b.s0, s1 = a.s1 + b.s1, s2 = a.s2 + b.s2;
  const double e = a.ss + b.ss - (s0 * s0 + s1 * s1 + s2 * s2) / w;
  return e > 0 ? e : 0;
}

// The plane of triangle (a, b, c) (local coordinates) as a quadric weighted
// by a third of its area, and that weight; false for a degenerate triangle.
bool thirdAreaPlane(const Vec3& a, const Vec3& b, const Vec3& c, Quadric* plane, double* weight) {
  const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
  const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
  const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 0)) return false;
  const double mx = nx / len, my = ny / len, mz = nz / len;
  const double d = -(mx * a.x + my * a.y + mz * a.z);
  *weight = len / 6.0;
  *plane = Quadric{};
  plane->addPlane(mx, my, mz, d, *weight);
  return true;
}

void addColorShare(ColorMoments& m, double w, const Rgb& rgb) {
  m.w += w;
  m.s0 += w * rgb.r; m.s1 += w * rgb.g; m.s2 += w * rgb.b;
  m.ss += w * (double(rgb.r) * rgb.r + double(rgb.g) * rgb.g + double(rgb.b) * rgb.b);
}

// Vertex -> incident triangles, in one flat pool. A vertex whose list
// outgrows its slot moves to the end of the pool (amortised, no per-collapse
// allocation once the pool has grown).
class VertexTriangles {
 public:
  void build(const std::vector<Tri>& tris, std::size_t vertices) {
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
    pool_.assign(o, kNone);
    pool_.reserve(static_cast<std::size_t>(o) * 2);
    for (uint32_t t = 0; t < tris.size(); ++t)
      for (uint32_t v : tris[t].v) pool_[off_[v] + cnt_[v]++] = t;
  }
  std::span<const uint32_t> of(uint32_t v) const { return {pool_.data() + off_[v], cnt_[v]}; }
  void assign(uint32_t v, const std::vector<uint32_t>& list) {
    const uint32_t n = static_cast<uint32_t>(list.size());
    if (n > cap_[v]) {
      off_[v] = static_cast<uint32_t>(pool_.size());
      cap_[v] = n * 2;
      pool_.resize(pool_.size() + cap_[v], kNone);
    }
    std::copy(list.begin(), list.end(), pool_.begin() + off_[v]);
    cnt_[v] = n;
  }

 private:
  std::vector<uint32_t> pool_, off_, cnt_, cap_;
};

// One candidate contraction: `removed` disappears, `kept` moves to `pos`.
struct Plan {
  uint32_t removed = kNone, kept = kNone;
  Vec3 pos;
  double cost = kInf;
  bool valid() const { return removed != kNone; }
};

// 16 bytes, so that a node's four children span one or two cache lines. The
// cost is rounded to float (ties then go by edge); `stamp` is version[a] +
// version[b] when evaluated: versions only grow, so an equal sum means both
// are unchanged.
struct HeapEntry {
  float cost;
  uint32_t a, b;  // the edge, a < b
  uint32_t stamp;
  // Pop order: cheapest first, ties by edge (deterministic), as one
  // 128-bit integer (compared without branches): the cost's bits mapped so
  // that integer order is float order (negative floats reversed; -0 taken as
  // +0, which float comparison holds equal), then a, then b. (Costs are
  // never NaN: only finite ones are pushed.)
  unsigned __int128 key() const {
    uint32_t u;
    const float c = cost + 0.0f;  // -0 -> +0
    std::memcpy(&u, &c, sizeof u);
    u = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
    return (unsigned __int128)((uint64_t(u) << 32) | a) << 32 | b;
  }
};

using EdgeHeap = QuadHeap<HeapEntry>;

class Simplifier {
 public:
  Simplifier(const HeightGrid& grid, TileMesh&& mesh, const SimplifyOptions& options)
      : grid_(grid), frame_(GridFrame::of(grid)), opt_(options), mesh_(std::move(mesh)) {}
  // The grid mesh of `grid`, built only if the bulk stage cannot start from
  // the grid itself.
  Simplifier(const HeightGrid& grid, const SimplifyOptions& options)
      : grid_(grid), frame_(GridFrame::of(grid)), opt_(options), fromGrid_(true) {}

  TileMesh run(SimplifyStats* stats);

 private:
  bool greedyOnly(TileMesh* out);
  // GreedyInsertionOptions::stepTolerance for a bulk stage to `bound` metres.
  double greedyStepTolerance(double bound) const;
  // Setup.
  void initQuadricsAndColors();
  void classifyVertices();
  // The corners after and before v in each of its triangles, in fan order.
  void fanCorners(uint32_t v, std::vector<uint32_t>* nexts, std::vector<uint32_t>* prevs) const;
  mutable std::vector<uint32_t> nextsScratch_, prevsScratch_;
  void segmentPlanarRegions();
  // Topology and geometry tests.
  void ringOf(uint32_t v, std::vector<uint32_t>& out) const;
  int sharedTriangles(uint32_t a, uint32_t b) const;
  bool linkConditionHolds(uint32_t a, uint32_t b);
  bool mayRemoveOnto(uint32_t r, uint32_t k, int shared) const;
  bool mayShortenOutline(uint32_t r, uint32_t k) const;
  // p, moved onto a line of opt_.cutLines it lies beside (closer than
  // kCutLineSnapPixels, not on it); x and y separately.
  Vec3 ontoCutLines(Vec3 p) const {
    const double sx = SimplifyOptions::kCutLineSnapPixels * frame_.dx;
    const double sy = SimplifyOptions::kCutLineSnapPixels * frame_.dy;
    for (double line : {opt_.cutLines.xmin, opt_.cutLines.xmax})
      if (std::fabs(p.x - line) < sx) p.x = line;
    for (double line : {opt_.cutLines.ymin, opt_.cutLines.ymax})
      if (std::fabs(p.y - line) < sy) p.y = line;
    return p;
  }
  // On one of the window's four border lines (the outermost pixel centres).
  bool onWindowBorder(const Vec3& p) const {
    return p.x == grid_.xs.front() || p.x == grid_.xs.back() || p.y == grid_.ys.front() || p.y == grid_.ys.back();
  }
  // Whether refitHeights moves v (SimplifyOptions::refitBorderHeights):
  // interior and hole-outline vertices always; the others (window border,
  // hole corners, non-manifold points) with refitBorderHeights, or, with
  // bordersSlide, when off the window border.
  bool refitsHeightOf(uint32_t v) const {
    if (kind_[v] == kDead || vt_.of(v).empty()) return false;
    if (kind_[v] == kFree || kind_[v] == kHoleLine || opt_.refitBorderHeights) return true;
    return opt_.bordersSlide && !onWindowBorder(mesh_.positions[v]);
  }
  template <class F>
  bool forEachNewTriangle(const Plan& p, F&& f) const;
  bool fanStaysValid(const Plan& p) const;
  bool verticalErrorWithin(const Plan& p, double bound) const;
  bool refusedByWitness(const Plan& p, double bound) const;
  bool pixelsWithin(const Plan& p, double bound) const;
  void sizeBlockPlanes();
  bool triangleWithin(const Vec3& a, const Vec3& b, const Vec3& c, double limit) const;
  double cost(const Plan& p) const;
  // The parts of an edge's cost that do not depend on the placement.
  struct EdgeCost {
    Quadric q;          // quadric_[a] + quadric_[b]
    double color = 0;   // colorWeight2_ * merged colour error (0 without colour)
  };
  EdgeCost edgeCostOf(uint32_t a, uint32_t b) const;
  double costAt(const EdgeCost& c, const Vec3& pos) const;
  // Collapse.
  void collapse(const Plan& p);
  // The two queues.
  void bestTargets(uint32_t u, std::vector<std::pair<double, uint32_t>>& out);
  void bucketStage(double bound);
  // The exact evaluation of an edge: its valid placements, cheapest first
  // (up to four), into placements_; returns the cheapest (invalid: none).
  Plan evaluateEdge(uint32_t a, uint32_t b);
  std::array<Plan, 4> placements_;
  int placementCount_ = 0;
  double estimateEdge(uint32_t a, uint32_t b);
  void heapStage(double bound, bool onlyFlipped = false);
  struct TriError { double max = -1; };  // < 0: unknown
  bool errorOf(const Vec3& a, const Vec3& b, const Vec3& c, double limit, TriError* out) const;
  int64_t flipPass();
  bool tryFlip(uint32_t t1, int e);
  // Flip refusals that only depend on the two triangles: refused again
  // while neither changed (triStamp_ bumps with every change of a triangle).
  struct FlipRefusal {
    uint32_t t2 = kNone, stamp1 = 0, stamp2 = 0;
  };
  std::vector<uint32_t> triStamp_;
  std::vector<FlipRefusal> flipRefusals_;  // per triangle edge, 3 t + e
  // flipPass skips a triangle none of whose corners saw a triangle change
  // since its last visit: every edge of it would be refused again as it was
  // (the refusals above, locked corners, an edge whose other side or
  // diagonal is as it was), without a side effect. flipClock_ orders the
  // visits and the changes (noteChanged, with every bump of triStamp_).
  std::vector<uint64_t> vertexChangedAt_, triVisitedAt_;
  uint64_t flipClock_ = 1;
  void noteChanged(uint32_t t) {
    ++triStamp_[t];
    const uint64_t now = ++flipClock_;
    for (uint32_t v : mesh_.triangles[t].v) vertexChangedAt_[v] = now;
  }
  void refitHeights(int passes, double growth, double limit);
  int64_t trianglesInRegion_ = 0;  // the grid triangles the ratio target is a share of
  bool targetReached() const { return keptEstimate_ <= targetTriangles_; }
  // Ratio mode: triangle t's share of the count held against the target
  // (SimplifyOptions::ratioRegion); 1 for every triangle without a region.
  int keptWeight(uint32_t t) const;
  void addKept(uint32_t t, int sign) { keptEstimate_ += sign * keptWeight(t); }
  TileMesh compactResult();

  Vec3 local(const Vec3& p) const { return {p.x - origin_.x, p.y - origin_.y, p.z - origin_.z}; }

  const HeightGrid& grid_;
  GridFrame frame_;
  SimplifyOptions opt_;
  TileMesh mesh_;
  bool fromGrid_ = false;  // mesh_ is not (yet) the grid mesh: the bulk stage starts from the grid
  bool evenLattice_ = false;  // evenlySpacedCentres(grid_)
  Vec3 origin_;
  bool useColor_ = false;
  double colorWeight2_ = 0;
  double minHeight_ = 0;  // smallest height seen from above a triangle may have (metres; hasMinHeight)

  // Per kBlock x kBlock pixel block: least-squares plane z = z0 + gx (x - x0)
  // + gy (y - y0) through its valid pixels and the largest residual (NaN-free
  // blocks and blocks with holes alike; an all-nodata block has residual -1).
  // Computed on first use (blockPlane): only triangles spanning at least
  // kMinBlockSpan + 1 blocks each way use them.
  static constexpr int kBlock = 8;
  static constexpr int kMinBlockSpan = 16;
  struct BlockPlane { double x0, y0, z0, gx, gy, residual; bool computed; };
  mutable std::vector<BlockPlane> blocks_;
  const BlockPlane& blockPlane(int bx, int by) const;
  int blocksX_ = 0, blocksY_ = 0;
  mutable std::vector<uint8_t> clearScratch_;
  mutable std::vector<uint32_t> witness_;  // per vertex: the pixel that refused its last removal, or kNone
  std::vector<uint32_t> ownPixel_;         // per vertex: the pixel it stands on, or kNone
  mutable uint32_t violation_ = kNone;     // the pixel that made the last triangleWithin fail
  struct SizedTriangle {  // pixelsWithin's scan order: (plan's position, *u, *w) by twice its area
    double area2;
    const Vec3 *u, *w;
  };
  mutable std::vector<SizedTriangle> bySize_;

  std::vector<Quadric> quadric_;
  std::vector<ColorMoments> color_;
  std::vector<uint8_t> kind_, planar_, queued_;
  std::vector<std::vector<uint32_t>> buckets_;
  std::vector<uint32_t> version_;
  std::vector<uint8_t> triAlive_;
  std::vector<uint8_t> flipped_;  // vertex of a flipped edge's quadrilateral, since the last heap stage
  std::vector<TriError> triError_;  // cached errorOf per triangle (flip passes)
  VertexTriangles vt_;
  int64_t aliveTriangles_ = 0, targetTriangles_ = 0;
  int64_t keptEstimate_ = 0;   // sum of keptWeight over the alive triangles
  bool countRegion_ = false;   // ratio mode with a bounded ratioRegion
  mutable SimplifyStats stats_;
  // forEachNewTriangle's gathered corners; meshEpoch_ changes with every
  // change of triangles or positions.
  struct FanTri { Vec3 u, w; };  // the triangle is (moving vertex, u, w), counter-clockwise
  struct FanCache {
    uint32_t removed = kNone, kept = kNone;
    uint64_t epoch = 0;
    std::size_t removedSide = 0;  // tris[0, removedSide): around `removed`; then around `kept`
    std::vector<FanTri> tris;
  };
  mutable FanCache fan_;
  // The largest vertical error any live triangle may have (metres): the
  // bulk stage's bound once it ran (kInf: not known, e.g. a mesh handed
  // in); collapses and flips keep every triangle within the stage's bound,
  // and stages only grow.
  double meshBound_ = kInf;
  // In heapStage while its bound >= meshBound_: every live triangle meets
  // it (and the minimum height), so the plans' unchanged triangles are not
  // checked again (forEachNewTriangle).
  bool unchangedWithinBound_ = false;
  uint64_t meshEpoch_ = 1;

  // Scratch (no allocation per collapse once grown).
  std::vector<uint32_t> ringA_, ringB_, ringC_, ringU_, listScratch_;
  std::vector<std::pair<double, uint32_t>> targets_;
  std::vector<double> refitR_, refitL_;  // refitHeights: residual and lambda per fan pixel (grown, never shrunk)
  // refitHeights: each triangle's pixel rows (row, first and last column),
  // rasterised once for its three corners and every pass (the refit moves
  // heights only, never x or y).
  struct PixelSpan {
    int row, colLo, colHi;
  };
  std::vector<uint32_t> spanStart_;  // per triangle: its first entry in spans_, kNone before its first use
  std::vector<uint32_t> spanEnd_;
  std::vector<PixelSpan> spans_;
};

int Simplifier::keptWeight(uint32_t t) const {
  if (!countRegion_) return 1;
  const Rect& r = opt_.ratioRegion;
  int inside = 0, outside = 0;
  for (uint32_t v : mesh_.triangles[t].v) {
    const Vec3& p = mesh_.positions[v];
    if (p.x > r.xmin && p.x < r.xmax && p.y > r.ymin && p.y < r.ymax) ++inside;
    else if (p.x < r.xmin || p.x > r.xmax || p.y < r.ymin || p.y > r.ymax) ++outside;
  }
  if (outside == 0) return 1;
  if (inside == 0) return 0;
  return SimplifyOptions::kRatioCrossingWeight;
}

// Per-vertex quadrics and colour moments from the planes of mesh_'s
// triangles (GH97: a third of each triangle's area to each corner): the
// heap's input, the bulk stage's mesh where it ran. (Quadrics summed from
// the grid's triangles onto the bulk mesh's vertices, as before session 11,
// cost a fifth of the town's simplify time for about the same triangles
// once the heap tries every placement: town 512^2 at 0.5 m 2187 -> 2257
// triangles, Bresse filled 3891 -> 3797, Montpellier 18158 -> 18284; at
// 0.5 % the RMSE within -5 to +6 %.) Colour: each vertex's colour once, weighted by the
// thirds of all its triangles, in vertex order.
void Simplifier::initQuadricsAndColors() {
  const std::size_t n = mesh_.positions.size();
  quadric_.assign(n, Quadric{});
  color_.assign(n, ColorMoments{});
  std::vector<double> weight(useColor_ ? n : 0, 0.0);
  for (const Tri& t : mesh_.triangles) {
    Quadric plane;
    double w;
    if (!thirdAreaPlane(local(mesh_.positions[t.v[0]]), local(mesh_.positions[t.v[1]]),
                        local(mesh_.positions[t.v[2]]), &plane, &w))
      continue;
    for (uint32_t v : t.v) {
      quadric_[v] += plane;
      if (useColor_) weight[v] += w;
    }
  }
  for (uint32_t v = 0; v < weight.size(); ++v)
    if (weight[v] > 0) addColorShare(color_[v], weight[v], mesh_.colors[v]);
}

// Interior vertices (closed fan) are free; a boundary vertex may slide along
// the window border only if its two boundary edges both lie on that border
// line and it is not a corner; a manifold boundary vertex off the border
// lines is on a hole outline (kHoleLine: mayRemoveOnto decides, from the
// outline as it is then); every other vertex is locked.
void Simplifier::fanCorners(uint32_t v, std::vector<uint32_t>* nexts, std::vector<uint32_t>* prevs) const {
  nexts->clear();
  prevs->clear();
  for (uint32_t t : vt_.of(v)) {
    const Tri& tr = mesh_.triangles[t];
    const int k = cornerOf(tr, v);
    nexts->push_back(tr.v[(k + 1) % 3]);
    prevs->push_back(tr.v[(k + 2) % 3]);
  }
}

void Simplifier::classifyVertices() {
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
    if (repeated) continue;  // non-manifold
    const FanEnds ends = fanEnds(nexts, prevs);  // boundary edges v -> outEnd, inEnd -> v
    const uint32_t outEnd = ends.outEnd, inEnd = ends.inEnd;
    const int boundary = ends.count;
    if (boundary == 0) { kind_[v] = kFree; continue; }
    if (boundary != 2 || outEnd == kNone || inEnd == kNone || !opt_.bordersSlide) continue;
    const Vec3& p = mesh_.positions[v];
    const Vec3& po = mesh_.positions[outEnd];
    const Vec3& pi = mesh_.positions[inEnd];
    const bool onX = p.x == xw || p.x == xe, onY = p.y == yn || p.y == ys;
    if (!onX && !onY) { kind_[v] = kHoleLine; continue; }
    if (onX && onY) continue;  // corner
    if (onX && po.x == p.x && pi.x == p.x) kind_[v] = kBorderX;
    if (onY && po.y == p.y && pi.y == p.y) kind_[v] = kBorderY;
  }
}

// Region growing on the pixel grid: planar pixels (all second differences
// within planarTolerance) joined 4-connected; regions of at least
// minPlanarRegion pixels are the planar regions.
void Simplifier::segmentPlanarRegions() {
  const std::size_t n = mesh_.positions.size();
  planar_.assign(n, 0);
  if (opt_.method != SimplifyMethod::kImproved) return;
  const int w = grid_.width, h = grid_.height;
  const std::size_t valid = std::count_if(grid_.z.begin(), grid_.z.end(), [](float z) { return !std::isnan(z); });
  if (valid != n) return;  // not the grid mesh of this grid: everything is complex
  std::vector<uint32_t> vertexOf(grid_.z.size(), kNone);
  uint32_t next = 0;
  for (std::size_t k = 0; k < grid_.z.size(); ++k)
    if (!std::isnan(grid_.z[k])) vertexOf[k] = next++;
  const double tol = opt_.planarTolerance;
  std::vector<uint8_t> flat(grid_.z.size(), 0);
  auto z = [&](int i, int j) { return grid_.z[grid_.index(i, j)]; };
  auto secondOk = [&](int i, int j, int di, int dj) {
    const int i0 = i - di, j0 = j - dj, i1 = i + di, j1 = j + dj;
    if (i0 < 0 || j0 < 0 || i1 >= w || j1 >= h || i1 < 0 || j1 < 0 || i0 >= w || j0 >= h) return true;
    const float a = z(i0, j0), b = z(i1, j1);
    if (std::isnan(a) || std::isnan(b)) return false;
    return std::fabs(double(a) + double(b) - 2.0 * z(i, j)) <= tol;
  };
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      if (!std::isnan(z(i, j)) && secondOk(i, j, 1, 0) && secondOk(i, j, 0, 1) && secondOk(i, j, 1, 1) &&
          secondOk(i, j, 1, -1))
        flat[grid_.index(i, j)] = 1;
  std::vector<uint32_t> queue;
  std::vector<uint8_t> seen(grid_.z.size(), 0);
  for (std::size_t s = 0; s < flat.size(); ++s) {
    if (!flat[s] || seen[s]) continue;
    queue.clear();
    queue.push_back(static_cast<uint32_t>(s));
    seen[s] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int i = static_cast<int>(queue[q] % w), j = static_cast<int>(queue[q] / w);
      const int ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
      for (int d = 0; d < 4; ++d) {
        if (ni[d] < 0 || nj[d] < 0 || ni[d] >= w || nj[d] >= h) continue;
        const std::size_t k = grid_.index(ni[d], nj[d]);
        if (flat[k] && !seen[k]) { seen[k] = 1; queue.push_back(static_cast<uint32_t>(k)); }
      }
    }
    if (static_cast<int64_t>(queue.size()) < opt_.minPlanarRegion) continue;
    for (uint32_t k : queue) planar_[vertexOf[k]] = 1;
    stats_.planarVertices += static_cast<int64_t>(queue.size());
  }
}

// The neighbours of v, unsorted, each once. A free vertex has a closed
// manifold fan (kept so by the link condition): its neighbours are exactly
// the "next" vertices of its triangles.
void Simplifier::ringOf(uint32_t v, std::vector<uint32_t>& out) const {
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

int Simplifier::sharedTriangles(uint32_t a, uint32_t b) const {
  int n = 0;
  for (uint32_t t : vt_.of(a)) {
    const Tri& tr = mesh_.triangles[t];
    n += (tr.v[0] == b) | (tr.v[1] == b) | (tr.v[2] == b);
  }
  return n;
}

// Edge (a, b) may be contracted without creating a non-manifold or
// duplicate triangle iff the common neighbours of a and b are exactly the
// apices of the triangles on the edge.
bool Simplifier::linkConditionHolds(uint32_t a, uint32_t b) {
  ringOf(a, ringA_);
  ringOf(b, ringB_);
  int common = 0;
  for (uint32_t x : ringA_)
    for (uint32_t y : ringB_) common += x == y;
  return common == sharedTriangles(a, b);
}

// The border rules: may r be removed onto neighbour k? `shared` is the number
// of triangles on edge (r, k) (1 = a boundary edge).
bool Simplifier::mayRemoveOnto(uint32_t r, uint32_t k, int shared) const {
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
bool Simplifier::mayShortenOutline(uint32_t r, uint32_t k) const {
  // r's fan is an open chain: its ends are the vertex after r on the
  // boundary edge leaving r and the one before r on the edge entering r.
  fanCorners(r, &nextsScratch_, &prevsScratch_);
  const FanEnds e = fanEnds(nextsScratch_, prevsScratch_);
  const uint32_t outEnd = e.outEnd, inEnd = e.inEnd;
  if (!evenLattice_ || e.count != 2 || outEnd == kNone || inEnd == kNone || outEnd == inEnd) return false;
  if (k != outEnd && k != inEnd) return false;
  const uint32_t pi = ownPixel_[inEnd], pr = ownPixel_[r], po = ownPixel_[outEnd];
  if (pi == kNone || pr == kNone || po == kNone) return false;
  // Lattice coordinates with y pointing north (rows run south), so that
  // orientations agree with the raster frame's.
  const int64_t w = grid_.width;
  const int64_t ix = pi % w, iy = -int64_t(pi / w), rx = pr % w, ry = -int64_t(pr / w), ox = po % w,
                oy = -int64_t(po / w);
  const int64_t turn = (rx - ix) * (oy - ry) - (ry - iy) * (ox - rx);  // > 0: left, < 0: right
  const int64_t dot = (rx - ix) * (ox - rx) + (ry - iy) * (oy - ry);
  if (turn == 0) return dot > 0;
  if (!opt_.cutHoleCorners || turn != -1) return false;
  const Rect& area = opt_.cutHoleCornersInside;
  for (uint32_t v : {inEnd, r, outEnd}) {
    const Vec3& p = mesh_.positions[v];
    if (!(p.x > area.xmin && p.x < area.xmax && p.y > area.ymin && p.y < area.ymax)) return false;
  }
  return true;
}

// Calls f(a, b, c) for every triangle the plan changes, as it would be after
// the collapse (triangles on the edge vanish and are skipped).
template <class F>
bool Simplifier::forEachNewTriangle(const Plan& p, F&& f) const {
  const bool keptMoves = !(p.pos == mesh_.positions[p.kept]);
  // The corners of the changed triangles (the plans of one edge share
  // them), gathered once per (removed, kept) and mesh state.
  if (fan_.removed != p.removed || fan_.kept != p.kept || fan_.epoch != meshEpoch_) {
    fan_.removed = p.removed;
    fan_.kept = p.kept;
    fan_.epoch = meshEpoch_;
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
  const std::size_t end = keptMoves ? fan_.tris.size() : fan_.removedSide;
  // Placed on the removed vertex, the kept one moves there and the removed
  // side's triangles keep their corners: while every live triangle is known
  // to meet the stage's bound (unchangedWithinBound_), they cannot refuse
  // the plan, so only the kept side's are visited.
  const std::size_t begin = unchangedWithinBound_ && p.pos == mesh_.positions[p.removed] ? fan_.removedSide : 0;
  for (std::size_t i = begin; i < end; ++i)
    if (!f(p.pos, fan_.tris[i].u, fan_.tris[i].w)) return false;
  return true;
}

bool Simplifier::fanStaysValid(const Plan& p) const {
  return forEachNewTriangle(p, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    return hasMinHeight(a, b, c, minHeight_);
  });
}

// Exact: every valid pixel centre under a changed triangle is interpolated
// on it. The changed triangles cover exactly the union of the old
// triangles around the edge (the collapse keeps the outline of that star).
// Up to four pixels are tried first, each a cheap early reject: the one
// that refused the last plan removing the same vertex (retries mostly fail
// on the same pixel), the vertex's own pixel (the bulk stage inserted it as
// the worst of its triangle), the one that refused the last plan removing
// the kept vertex (town tile: 42 % fewer pixels interpolated, heap 18 %
// faster, the same result), and, when the kept vertex moves (the quadric's
// optimum, the midpoint), its own pixel (3-7 % faster on every benchmark
// input, the same result). A pixel only rejects when it lies
// inside a new triangle (closed, without the rasteriser's tolerance, so the
// full scan would visit it too).
bool Simplifier::verticalErrorWithin(const Plan& p, double bound) const {
  return !refusedByWitness(p, bound) && pixelsWithin(p, bound);
}

// The early rejects of verticalErrorWithin: true when one of the three
// remembered pixels lies inside a new triangle and off it by more than the
// bound. No side effect but a statistic.
bool Simplifier::refusedByWitness(const Plan& p, double bound) const {
  if (bound == kInf || witness_.empty()) return false;
  const double limit = bound - 1e-9;
  auto refusedBy = [&](uint32_t w) {
    if (w == kNone) return false;
    const int col = int(w % uint32_t(grid_.width)), row = int(w / uint32_t(grid_.width));
    const Vec3 q{grid_.xs[col], grid_.ys[row], 0};
    const double z = grid_.z[w];
    return !forEachNewTriangle(p, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
      // All three sides, not the first failing one: which side a pixel is
      // off is data-dependent, one branch per triangle instead of up to
      // three mispredicted ones (town 3-4 % faster, real DSMs 3-13 %).
      if (!((orient2d(a, b, q) >= 0) & (orient2d(b, c, q) >= 0) & (orient2d(c, a, q) >= 0))) return true;
      return !(std::fabs(planeOf(a, b, c).at(q.x, q.y) - z) > limit);
    });
  };
  const uint32_t w = witness_[p.removed], own = ownPixel_[p.removed], other = witness_[p.kept];
  const uint32_t keptOwn = p.pos == mesh_.positions[p.kept] ? kNone : ownPixel_[p.kept];
  if (refusedBy(w) || (own != w && refusedBy(own)) || (other != w && other != own && refusedBy(other)) ||
      (keptOwn != w && keptOwn != own && keptOwn != other && refusedBy(keptOwn))) {
    ++stats_.witnessRejects;
    return true;
  }
  return false;
}

// The full scan of verticalErrorWithin; a failure remembers its pixel as
// the removed vertex's witness. The new triangles are scanned smallest
// first: a refused plan mostly fails in one of its small triangles (the
// slivers at a wall), and the large ones it passes before that were the
// bulk of a refusal's scan (town 512^2: 1.6 M of the 1.7 M pixels of the
// refused scans came before the failing triangle in the fan's order, 0.1
// M smallest first). The order changes which violating pixel is found
// first (the next witness), never the decision.
bool Simplifier::pixelsWithin(const Plan& p, double bound) const {
  if (bound == kInf) return true;
  const double limit = bound - 1e-9;  // margin for rounding between this check and measureVerticalError
  violation_ = kNone;
  bySize_.clear();
  forEachNewTriangle(p, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    bySize_.push_back({orient2d(a, b, c), &b, &c});
    return true;
  });
  // Insertion sort, stable (the fan's order among equal areas): fans are small.
  for (std::size_t i = 1; i < bySize_.size(); ++i)
    for (std::size_t j = i; j > 0 && bySize_[j].area2 < bySize_[j - 1].area2; --j) std::swap(bySize_[j], bySize_[j - 1]);
  bool ok = true;
  for (const SizedTriangle& t : bySize_)
    if (!triangleWithin(p.pos, *t.u, *t.w, limit)) {
      ok = false;
      break;
    }
  if (!ok && !witness_.empty()) witness_[p.removed] = violation_;
  return ok;
}

void Simplifier::sizeBlockPlanes() {
  blocksX_ = (grid_.width + kBlock - 1) / kBlock;
  blocksY_ = (grid_.height + kBlock - 1) / kBlock;
  blocks_.assign(std::size_t(blocksX_) * blocksY_, BlockPlane{});
}

const Simplifier::BlockPlane& Simplifier::blockPlane(int bx, int by) const {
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
      n += 1; sx += x; sy += y; sz += z; sxx += x * x; sxy += x * y; syy += y * y; sxz += x * z; syz += y * z;
    }
  if (n == 0) { bp.residual = -1; return bp; }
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

// Exact: is every valid pixel centre inside the closed triangle (the pixel
// set of forEachPixelInTriangle) within `limit` of the triangle's plane?
// In a triangle spanning more than kMinBlockSpan blocks each way, a block
// whose four corner pixel centres are inside it is cleared without visiting
// its pixels when the bound |plane - block plane| at its corners (a linear
// function: its maximum over the block is at a corner) plus the block's
// residual is within the limit; every other pixel is interpolated. (From
// three blocks on, as before session 12, the tests and the planes cost more
// than the pixels they save: town 512^2 7 % slower, the same result.)
bool Simplifier::triangleWithin(const Vec3& a, const Vec3& b, const Vec3& c, double limit) const {
  const TrianglePlane plane = planeOf(a, b, c);
  const float* z = grid_.z.data();
  const double* xs = grid_.xs.data();
  const int w = grid_.width;
  // Columns colLo..colHi of one row: the largest |plane - z| (NaN, nodata,
  // never counts: the comparison is false), checked once per span.
  auto spanOk = [&](int row, int colLo, int colHi) {
    const double y = grid_.ys[row];
    const float* zr = z + std::size_t(row) * w;
    const double worst = rowMaxPlaneDeviation(xs, zr, colLo, colHi, plane, y);
    stats_.pixelChecks += colHi - colLo + 1;
    if (worst <= limit) return true;
    for (int col = colLo; col <= colHi; ++col)
      if (std::fabs(plane.at(xs[col], y) - zr[col]) > limit) {
        violation_ = uint32_t(std::size_t(row) * w + col);
        break;
      }
    return false;
  };
  const double xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
  const double ymin = std::min({a.y, b.y, c.y}), ymax = std::max({a.y, b.y, c.y});
  // Blocks only pay off for triangles spanning several of them.
  const int bi0 = std::max(0, int(std::floor((xmin - frame_.x0) / frame_.dx)) / kBlock);
  const int bi1 = std::min(blocksX_ - 1, int(std::ceil((xmax - frame_.x0) / frame_.dx)) / kBlock);
  const int bj0 = std::max(0, int(std::floor((frame_.y0 - ymax) / frame_.dy)) / kBlock);
  const int bj1 = std::min(blocksY_ - 1, int(std::ceil((frame_.y0 - ymin) / frame_.dy)) / kBlock);
  if (blocks_.empty() || bi1 - bi0 < kMinBlockSpan || bj1 - bj0 < kMinBlockSpan)
    return forEachPixelRowInTriangle(grid_, frame_, a, b, c, spanOk);
  const int nbx = bi1 - bi0 + 1;
  clearScratch_.assign(std::size_t(nbx) * (bj1 - bj0 + 1), 0);
  auto inside = [&](double x, double y) {
    const Vec3 p{x, y, 0};
    // Same closed test as the rasteriser, with its tolerance shrunk to 0
    // (a corner exactly on an edge is inside both ways).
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
      double worst = 0;
      for (int k = 0; k < 4; ++k) {
        const double x = bx[k & 1], y = by[k >> 1];
        worst = std::max(worst, std::fabs(plane.at(x, y) - (bp.z0 + bp.gx * (x - bp.x0) + bp.gy * (y - bp.y0))));
      }
      if (bp.residual < 0 || worst + bp.residual + 1e-9 <= limit) {
        clearScratch_[std::size_t(bj - bj0) * nbx + (bi - bi0)] = 1;
        anyClear = true;
      }
    }
  if (!anyClear) return forEachPixelRowInTriangle(grid_, frame_, a, b, c, spanOk);
  return forEachPixelRowInTriangle(grid_, frame_, a, b, c, [&](int row, int colLo, int colHi) {
    const int bj = row / kBlock;
    if (bj < bj0 || bj > bj1) return spanOk(row, colLo, colHi);
    const uint8_t* clear = clearScratch_.data() + std::size_t(bj - bj0) * nbx;
    // Cleared blocks are skipped; the other stretches of the span are scanned.
    for (int col = colLo; col <= colHi;) {
      const int bi = col / kBlock;
      const int end = std::min(colHi, bi * kBlock + kBlock - 1);
      if (bi < bi0 || bi > bi1 || !clear[bi - bi0]) {
        if (!spanOk(row, col, end)) return false;
      }
      col = end + 1;
    }
    return true;
  });
}

Simplifier::EdgeCost Simplifier::edgeCostOf(uint32_t a, uint32_t b) const {
  EdgeCost c;
  c.q = quadric_[a] + quadric_[b];
  if (useColor_) c.color = colorWeight2_ * mergedColorError(color_[a], color_[b]);
  return c;
}

double Simplifier::costAt(const EdgeCost& c, const Vec3& pos) const {
  const Vec3 l = local(pos);
  double e = c.q.eval(l.x, l.y, l.z);
  if (useColor_) e += c.color;
  return e;
}

double Simplifier::cost(const Plan& p) const { return costAt(edgeCostOf(p.removed, p.kept), p.pos); }

void Simplifier::collapse(const Plan& p) {
  const uint32_t r = p.removed, k = p.kept;
  ++meshEpoch_;
  if (countRegion_) {
    for (uint32_t t : vt_.of(k)) addKept(t, -1);
    for (uint32_t t : vt_.of(r))
      if (!hasCorner(mesh_.triangles[t], k))
        addKept(t, -1);
  }
  listScratch_.clear();
  for (uint32_t t : vt_.of(k)) {
    const Tri& tr = mesh_.triangles[t];
    if (hasCorner(tr, r)) {
      triAlive_[t] = 0;
      --aliveTriangles_;
    } else {
      listScratch_.push_back(t);
    }
  }
  for (uint32_t t : vt_.of(r)) {
    if (!triAlive_[t]) continue;
    Tri& tr = mesh_.triangles[t];
    for (uint32_t& v : tr.v)
      if (v == r) v = k;
    listScratch_.push_back(t);
  }
  // The triangles that died are still listed by the apices of the edge.
  ringOf(k, ringC_);  // uses the old list of k: the apices are in it
  vt_.assign(k, listScratch_);
  for (uint32_t t : listScratch_) triError_[t] = TriError{}, noteChanged(t);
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
  if (countRegion_)
    for (uint32_t t : listScratch_) addKept(t, +1);
  else
    keptEstimate_ = aliveTriangles_;
  quadric_[k] += quadric_[r];
  color_[k].add(color_[r]);
  kind_[r] = kDead;
  vt_.assign(r, {});
}

// Removal targets of u, cheapest first (cheap error: half-edge collapse,
// quadric and colour evaluated at the target; no solve).
void Simplifier::bestTargets(uint32_t u, std::vector<std::pair<double, uint32_t>>& out) {
  out.clear();
  ringOf(u, ringA_);
  for (uint32_t v : ringA_) {
    if (!mayRemoveOnto(u, v, kind_[u] == kFree ? 2 : sharedTriangles(u, v))) continue;
    Plan p{u, v, mesh_.positions[v], 0};
    out.push_back({cost(p), v});
  }
  std::sort(out.begin(), out.end());
}

int bucketOf(double cost) {
  constexpr int kBuckets = 256;
  if (!(cost > 1e-30)) return 0;
  int e = 0;
  const double m = std::frexp(cost, &e);  // cost = m 2^e, m in [0.5, 1)
  const int b = 2 * (e + 100) + (m >= 0.7071 ? 1 : 0);
  return std::clamp(b, 1, kBuckets - 1);
}

// The bucket queue of the planar regions: candidates (planar vertices,
// with their cheapest removal target by the cheap error) sorted into
// half-octave buckets of that error; the lowest bucket is drained in one
// step, every pair of it contracted unless its re-evaluated error has moved
// it to a higher bucket; neighbours of a contraction are re-queued with
// their new error. No exact ordering inside a bucket (LIFO), no solve.
void Simplifier::bucketStage(double bound) {
  constexpr int kBuckets = 256;
  buckets_.resize(kBuckets);
  for (auto& b : buckets_) b.clear();
  const uint32_t n = static_cast<uint32_t>(mesh_.positions.size());
  auto enqueue = [&](uint32_t u, int* cursor) {
    if (queued_[u] || !planar_[u] || kind_[u] == kLocked || kind_[u] == kDead) return;
    bestTargets(u, targets_);
    if (targets_.empty()) return;
    const int b = bucketOf(targets_.front().first);
    buckets_[b].push_back(u);
    queued_[u] = 1;
    if (cursor && b < *cursor) *cursor = b;
  };
  std::fill(queued_.begin(), queued_.end(), 0);
  for (uint32_t u = 0; u < n; ++u) enqueue(u, nullptr);
  ++stats_.bucketPasses;
  int cursor = 0;
  while (cursor < kBuckets && !targetReached()) {
    if (buckets_[cursor].empty()) { ++cursor; continue; }
    const uint32_t u = buckets_[cursor].back();
    buckets_[cursor].pop_back();
    queued_[u] = 0;
    if (kind_[u] == kDead) continue;
    bestTargets(u, targets_);
    if (targets_.empty()) continue;
    const int b = bucketOf(targets_.front().first);
    if (b > cursor) {
      buckets_[b].push_back(u);
      queued_[u] = 1;
      continue;
    }
    ringOf(u, ringU_);
    for (std::size_t t = 0; t < targets_.size() && t < 3; ++t) {
      const uint32_t v = targets_[t].second;
      const Plan p{u, v, mesh_.positions[v], targets_[t].first};
      if (!linkConditionHolds(u, v) || !fanStaysValid(p)) continue;
      if (!verticalErrorWithin(p, bound)) { ++stats_.rejectedByError; continue; }
      collapse(p);
      ++stats_.bucketCollapses;
      for (uint32_t w : ringU_) {
        if (queued_[w]) continue;  // re-evaluated when popped
        enqueue(w, &cursor);
      }
      break;
    }
  }
}

// The exact evaluation of edge (a, b): every allowed contraction (both
// half-edge directions the border rules allow; for two free vertices the
// optimal position of the 3x3 system, the endpoints and the midpoint), the
// valid ones (no flip, no sliver) kept in placements_, cheapest first (ties
// in the order above): when the cheapest fails the vertical bound, the heap
// tries the next (town 512^2 at 0.5 m with six flip rounds: 3514 -> 1969
// triangles; 3213 of the 4592 heap collapses at the default are such
// fallbacks: the optimal position often lands a vertex off a wall that an
// endpoint keeps). The
// link condition is the caller's to test (no placement depends on it).
Plan Simplifier::evaluateEdge(uint32_t a, uint32_t b) {
  placementCount_ = 0;
  ++stats_.edgeEvaluations;
  const int shared = sharedTriangles(a, b);
  if (shared < 1) return Plan{};
  const EdgeCost ec = edgeCostOf(a, b);
  auto consider = [&](uint32_t r, uint32_t k, const Vec3& pos) {
    const Plan p{r, k, pos, costAt(ec, pos)};
    if (!fanStaysValid(p)) return;
    int i = placementCount_++;  // insertion: stable, cheapest first
    for (; i > 0 && p.cost < placements_[i - 1].cost; --i) placements_[i] = placements_[i - 1];
    placements_[i] = p;
  };
  if (kind_[a] == kFree && kind_[b] == kFree) {
    const uint32_t k = std::min(a, b), r = std::max(a, b);
    double x, y, z;
    if (ec.q.minimizer(&x, &y, &z)) consider(r, k, ontoCutLines({x + origin_.x, y + origin_.y, z + origin_.z}));
    const Vec3& pa = mesh_.positions[a];
    const Vec3& pb = mesh_.positions[b];
    consider(r, k, pa);
    consider(r, k, pb);
    consider(r, k, ontoCutLines({(pa.x + pb.x) / 2, (pa.y + pb.y) / 2, (pa.z + pb.z) / 2}));
  } else {
    if (mayRemoveOnto(a, b, shared)) consider(a, b, mesh_.positions[b]);
    if (mayRemoveOnto(b, a, shared)) consider(b, a, mesh_.positions[a]);
  }
  return placementCount_ > 0 ? placements_[0] : Plan{};
}

// A lower bound of evaluateEdge(a, b).cost, without its topology and flip
// tests: the cheapest placement evaluateEdge considers, valid or not (kInf
// when the border rules allow none). The heap is keyed by it: an edge whose
// cheapest placement turns out invalid when popped goes back with its exact
// cost, so the pop order is the one of exact costs.
double Simplifier::estimateEdge(uint32_t a, uint32_t b) {
  if (kind_[a] == kFree && kind_[b] == kFree) {
    const EdgeCost ec = edgeCostOf(a, b);
    const Vec3& pa = mesh_.positions[a];
    const Vec3& pb = mesh_.positions[b];
    double best = std::min({costAt(ec, pa), costAt(ec, pb),
                            costAt(ec, {(pa.x + pb.x) / 2, (pa.y + pb.y) / 2, (pa.z + pb.z) / 2})});
    double x, y, z;
    if (ec.q.minimizer(&x, &y, &z)) best = std::min(best, costAt(ec, {x + origin_.x, y + origin_.y, z + origin_.z}));
    return best;
  }
  const int shared = sharedTriangles(a, b);
  const bool ab = mayRemoveOnto(a, b, shared), ba = mayRemoveOnto(b, a, shared);
  if (!ab && !ba) return kInf;
  const EdgeCost ec = edgeCostOf(a, b);
  double best = kInf;
  if (ab) best = costAt(ec, mesh_.positions[b]);
  if (ba) best = std::min(best, costAt(ec, mesh_.positions[a]));
  return best;
}

// The exact heap (GH97) over every remaining edge, with re-evaluation of the
// edges around the kept vertex after each contraction; an edge popped with a
// stale evaluation is re-evaluated and pushed back.
// With onlyFlipped, the heap starts from the edges around the vertices
// flipPass touched (elsewhere nothing changed since the last stage at this
// bound, so every collapse there would be refused again).
void Simplifier::heapStage(double bound, bool onlyFlipped) {
  std::vector<HeapEntry> entries;
  const uint32_t n = static_cast<uint32_t>(mesh_.positions.size());
  std::vector<uint32_t> ring;
  for (uint32_t a = 0; a < n; ++a) {
    if (kind_[a] == kDead || vt_.of(a).empty()) continue;
    ringOf(a, ring);
    for (uint32_t b : ring) {
      if (b < a || (kind_[a] == kLocked && kind_[b] == kLocked)) continue;
      if (onlyFlipped && !flipped_[a] && !flipped_[b]) continue;
      const double c = estimateEdge(a, b);
      if (c < kInf) entries.push_back({float(c), a, b, version_[a] + version_[b]});
    }
  }
  auto stale = [&](const HeapEntry& e) {  // (one branch on the answer, not one per test)
    return (kind_[e.a] == kDead) | (kind_[e.b] == kDead) | (version_[e.a] + version_[e.b] != e.stamp);
  };
  EdgeHeap heap;
  heap.assign(std::move(entries));
  unchangedWithinBound_ = bound >= meshBound_;
  std::size_t purgeAt = 2 * heap.size() + 4096;
  while (!heap.empty() && !targetReached()) {
    if (heap.size() > purgeAt) {  // mostly stale entries: drop them
      heap.purge(stale);
      purgeAt = 2 * heap.size() + 4096;
    }
    const HeapEntry e = heap.top();
    heap.pop();
    if (stale(e)) continue;
    // The link condition (no placement depends on it) is tested after the
    // cheap witness rejects: the same decisions as testing it first.
    const Plan p = evaluateEdge(e.a, e.b);
    if (!p.valid()) continue;
    if (float(p.cost) != e.cost) {  // an estimate, or the neighbourhood changed since the evaluation
      if (linkConditionHolds(e.a, e.b)) heap.push({float(p.cost), e.a, e.b, e.stamp});
      continue;
    }
    // The placements in cost order, the first within the bound collapses.
    // (The link condition, which no placement changes, once before the
    // first full scan.)
    const Plan* chosen = nullptr;
    bool linkTested = false, unlinked = false;
    for (int i = 0; i < placementCount_ && !chosen && !unlinked; ++i) {
      const Plan& q = placements_[i];
      if (refusedByWitness(q, bound)) continue;
      if (!linkTested) {
        linkTested = true;
        unlinked = !linkConditionHolds(e.a, e.b);
        if (unlinked) break;
      }
      if (pixelsWithin(q, bound)) chosen = &q;
    }
    if (!chosen) {
      if (!unlinked) ++stats_.rejectedByError;
      continue;
    }
    const Plan q = *chosen;
    collapse(q);
    ++stats_.heapCollapses;
    stats_.placementFallbacks += chosen != &placements_[0];
    ++version_[q.kept];
    ++version_[q.removed];
    ringOf(q.kept, ring);
    for (uint32_t w : ring) {
      if (kind_[w] == kLocked && kind_[q.kept] == kLocked) continue;
      const uint32_t a = std::min(w, q.kept), b = std::max(w, q.kept);
      const double c = estimateEdge(a, b);
      if (c < kInf) heap.push({float(c), a, b, version_[a] + version_[b]});
    }
  }
  unchangedWithinBound_ = false;
}

// The largest |plane - z| over the valid pixel centres of the closed
// triangle; stops (returning false) as soon as it exceeds `limit`.
bool Simplifier::errorOf(const Vec3& a, const Vec3& b, const Vec3& c, double limit, TriError* out) const {
  const TrianglePlane plane = planeOf(a, b, c);
  double worst = 0;
  const bool ok = forEachPixelRowInTriangle(grid_, frame_, a, b, c, [&](int row, int colLo, int colHi) {
    const double y = grid_.ys[row];
    const float* zr = grid_.z.data() + std::size_t(row) * grid_.width;
    const double d = rowMaxPlaneDeviation(grid_.xs.data(), zr, colLo, colHi, plane, y);
    worst = d > worst ? d : worst;
    stats_.pixelChecks += colHi - colLo + 1;
    return worst <= limit;
  });
  out->max = worst;
  return ok;
}

// Error-driven edge flips (Lawson-style, on the vertical error instead of
// the Delaunay criterion): an interior edge (a, b) whose two triangles form
// a convex quadrilateral (a, d, b, c) is replaced by (c, d) when the largest
// vertical error over the quadrilateral's pixels drops. The vertex set, the
// footprint and every other triangle stay; no new error exceeds the old one,
// so every bound the mesh met still holds. The fans a half-edge collapse
// leaves behind (long slivers across walls) become triangulations on which
// more collapses pass. Returns the number of flips; visits triangles in
// index order (deterministic).
int64_t Simplifier::flipPass() {
  int64_t flips = 0;
  const uint32_t nt = static_cast<uint32_t>(mesh_.triangles.size());
  for (uint32_t t1 = 0; t1 < nt; ++t1) {
    if (!triAlive_[t1]) continue;
    const Tri& tr = mesh_.triangles[t1];
    const uint64_t seen = triVisitedAt_[t1];
    if ((vertexChangedAt_[tr.v[0]] < seen) & (vertexChangedAt_[tr.v[1]] < seen) & (vertexChangedAt_[tr.v[2]] < seen))
      continue;
    triVisitedAt_[t1] = ++flipClock_;
    for (int e = 0; e < 3; ++e) {
      if (!triAlive_[t1]) break;
      flips += tryFlip(t1, e);
    }
  }
  return flips;
}

// The flip of edge e of triangle t1 (its corners e, e + 1), when allowed
// and it does not raise the quadrilateral's largest error; only the
// triangle of the pair with the lower index flips (a pass visits each edge
// once).
bool Simplifier::tryFlip(uint32_t t1, int e) {
  const Tri tr1 = mesh_.triangles[t1];
  const uint32_t a = tr1.v[e], b = tr1.v[(e + 1) % 3], c = tr1.v[(e + 2) % 3];
  if (kind_[a] == kLocked || kind_[b] == kLocked) return false;
  FlipRefusal& refusal = flipRefusals_[3 * std::size_t(t1) + e];
  if (refusal.t2 != kNone && refusal.stamp1 == triStamp_[t1] && triAlive_[refusal.t2] &&
      refusal.stamp2 == triStamp_[refusal.t2])
    return false;
  // The other triangle on (a, b): it runs b -> a.
  uint32_t t2 = kNone, d = kNone;
  int onEdge = 0;
  for (uint32_t t : vt_.of(a)) {
    if (t == t1 || !triAlive_[t]) continue;
    const Tri& tr = mesh_.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tr.v[k] == b) {
        ++onEdge;
        if (tr.v[(k + 1) % 3] == a) t2 = t, d = tr.v[(k + 2) % 3];
      }
  }
  if (onEdge != 1 || t2 == kNone) return false;
  auto refuse = [&] {
    refusal = {t2, triStamp_[t1], triStamp_[t2]};
    return false;
  };
  if (t2 < t1 || c == d) return refuse();
  bool exists = false;
  for (uint32_t t : vt_.of(c)) {
    const Tri& tr = mesh_.triangles[t];
    exists |= hasCorner(tr, d);
  }
  if (exists) return false;
  const Vec3& pa = mesh_.positions[a];
  const Vec3& pb = mesh_.positions[b];
  const Vec3& pc = mesh_.positions[c];
  const Vec3& pd = mesh_.positions[d];
  if (!hasMinHeight(pa, pd, pc, minHeight_) || !hasMinHeight(pd, pb, pc, minHeight_)) return refuse();
  auto cached = [&](uint32_t t, const Vec3& x, const Vec3& y, const Vec3& z) -> const TriError& {
    if (triError_[t].max < 0) errorOf(x, y, z, kInf, &triError_[t]);
    return triError_[t];
  };
  const TriError& e1 = cached(t1, pa, pb, pc);
  const TriError& e2 = cached(t2, pb, pa, pd);
  // The flip may not raise the quadrilateral's largest error. Equal is
  // allowed: most useful flips move a sliver off the pixel that sets the
  // maximum elsewhere in the quadrilateral; a pass visits every edge once,
  // so flips back and forth are bounded by the number of passes.
  const double limit = std::max(e1.max, e2.max);
  TriError n1, n2;
  if (!errorOf(pa, pd, pc, limit, &n1) || !errorOf(pd, pb, pc, limit, &n2)) return refuse();
  // (a, b, c), (b, a, d) -> (a, d, c), (d, b, c).
  ++meshEpoch_;
  if (countRegion_) addKept(t1, -1), addKept(t2, -1);
  mesh_.triangles[t1] = {{a, d, c}};
  mesh_.triangles[t2] = {{d, b, c}};
  if (countRegion_) addKept(t1, +1), addKept(t2, +1);
  triError_[t1] = n1;
  triError_[t2] = n2;
  noteChanged(t1);
  noteChanged(t2);
  auto relist = [&](uint32_t v, uint32_t drop, uint32_t add) {
    listScratch_.clear();
    for (uint32_t t : vt_.of(v))
      if (t != drop) listScratch_.push_back(t);
    if (add != kNone) listScratch_.push_back(add);
    vt_.assign(v, listScratch_);
  };
  relist(a, t2, kNone);
  relist(b, t1, kNone);
  relist(c, kNone, t2);
  relist(d, kNone, t1);
  for (uint32_t v : {a, b, c, d}) ++version_[v], flipped_[v] = 1;
  return true;
}

// Gauss-Seidel on the least-squares heights: for a vertex v (which ones:
// refitsHeightOf) the mesh over its fan is
// z_mesh + dz * lambda_v (lambda_v the hat function of v: 1 at v, 0 at its
// triangles' other vertices), so the squared error of the fan's pixels is
// smallest at dz = sum lambda (z - z_mesh) / sum lambda^2. Each
// step never raises the total (the objective is convex and the step is its
// exact minimum along v's height) unless the clamp below shortens it;
// vertices are visited in index order (deterministic). A pixel on an edge
// of the fan counts for both triangles.
void Simplifier::refitHeights(int passes, double growth, double limit) {
  const uint32_t n = static_cast<uint32_t>(mesh_.positions.size());
  const double* xs = grid_.xs.data();
  spanStart_.assign(mesh_.triangles.size(), kNone);
  spanEnd_.assign(mesh_.triangles.size(), 0);
  spans_.clear();
  for (int pass = 0; pass < passes; ++pass) {
    for (uint32_t v = 0; v < n; ++v) {
      if (!refitsHeightOf(v)) continue;
      double sumLL = 0, sumLR = 0, worst = 0;
      std::size_t m = 0;  // fan pixels in refitR_, refitL_
      for (uint32_t t : vt_.of(v)) {
        const Tri& tr = mesh_.triangles[t];
        Vec3 q[3], hat[3];
        for (int k = 0; k < 3; ++k) {
          q[k] = mesh_.positions[tr.v[k]];
          hat[k] = {q[k].x, q[k].y, tr.v[k] == v ? 1.0 : 0.0};
        }
        const TrianglePlane plane = planeOf(q[0], q[1], q[2]);
        const TrianglePlane lambda = planeOf(hat[0], hat[1], hat[2]);
        if (spanStart_[t] == kNone) {
          spanStart_[t] = uint32_t(spans_.size());
          forEachPixelRowInTriangle(grid_, frame_, q[0], q[1], q[2], [&](int row, int colLo, int colHi) {
            spans_.push_back({row, colLo, colHi});
            return true;
          });
          spanEnd_[t] = uint32_t(spans_.size());
        }
        for (uint32_t sp = spanStart_[t]; sp < spanEnd_[t]; ++sp) {
          const int row = spans_[sp].row, colLo = spans_[sp].colLo, colHi = spans_[sp].colHi;
          const double y = grid_.ys[row];
          const float* zr = grid_.z.data() + std::size_t(row) * grid_.width;
          const std::size_t need = m + std::size_t(colHi - colLo + 1);
          if (refitR_.size() < need) refitR_.resize(2 * need), refitL_.resize(2 * need);
          m = rowRefitTerms(xs, zr, colLo, colHi, lambda, plane, y, refitR_.data(), refitL_.data(), m, &sumLL, &sumLR,
                            &worst);
        }
      }
      if (!(sumLL > 1e-12)) continue;
      double dz = sumLR / sumLL;
      // Clamped so that no pixel of the fan ends further from the surface
      // than growth times the fan's worst pixel before the step:
      // |r - dz l| <= growth * worst (the interval holds dz = 0).
      // A fan already beyond `limit` (the error bound's margin) is left as it is.
      if (worst > limit) continue;
      const double cap = std::min(growth * worst, limit);
      // When dz keeps every pixel within the cap with a margin rounding
      // cannot cross, it lies inside every pixel's interval and the clamp
      // would leave it as it is (no division per pixel). Pixels with l == 0
      // do not constrain the step (l < 0: a centre just outside, taken by
      // the rasteriser's slack).
      if (!refitStepWithinCap(refitR_.data(), refitL_.data(), m, dz, cap)) {
        double lo, hi;
        refitStepInterval(refitR_.data(), refitL_.data(), m, cap, &lo, &hi);
        dz = std::clamp(dz, std::min(lo, 0.0), std::max(hi, 0.0));
      }
      // Steps under a nanometre are rounding (an exact fit, a bound of 0):
      // moving by them could only add rounding to the errors.
      if (!(std::fabs(dz) >= 1e-9)) continue;
      mesh_.positions[v].z += dz;
      ++meshEpoch_;
    }
  }
}

TileMesh Simplifier::compactResult() {
  TileMesh out;
  const std::size_t n = mesh_.positions.size();
  std::vector<uint32_t> newIndex(n, kNone);
  for (uint32_t t = 0; t < mesh_.triangles.size(); ++t)
    if (triAlive_[t])
      for (uint32_t v : mesh_.triangles[t].v) newIndex[v] = 0;
  for (uint32_t v = 0; v < n; ++v) {
    if (newIndex[v] == kNone) continue;
    newIndex[v] = static_cast<uint32_t>(out.positions.size());
    out.positions.push_back(mesh_.positions[v]);
    if (mesh_.hasColors()) {
      const ColorMoments& m = color_[v];
      if (useColor_ && m.w > 0)
        out.colors.push_back({static_cast<float>(m.s0 / m.w), static_cast<float>(m.s1 / m.w),
                              static_cast<float>(m.s2 / m.w)});
      else
        out.colors.push_back(mesh_.colors[v]);
    }
  }
  for (uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
    if (!triAlive_[t]) continue;
    const Tri& tr = mesh_.triangles[t];
    out.triangles.push_back({{newIndex[tr.v[0]], newIndex[tr.v[1]], newIndex[tr.v[2]]}});
  }
  return out;
}

double Simplifier::greedyStepTolerance(double bound) const {
  const double t = opt_.greedyStepFactor * bound;
  return t > 0 && std::isfinite(t) ? std::max(t, opt_.greedyStepMinimum) : kInf;
}

// SimplifyMethod::kGreedy: greedy insertion alone, to the bound (error
// mode) or to the triangle target (ratio mode, down to rounding error).
// False where it cannot run (see greedyInsertionMesh).
bool Simplifier::greedyOnly(TileMesh* out) {
  if (!opt_.bordersSlide) return false;  // it keeps only the border vertices it inserts
  GreedyInsertionOptions gio;
  if (opt_.ratio > 0) {
    gio.bound = kGreedyRatioFloor;
    // The target counts what the region keeps; greedy insertion counts the
    // whole window's triangles (about evenly dense): scaled by the region's
    // share of the grid's triangles, plus the pieces of the triangles the
    // cut splits, a tile ends near the target (town 2048^2 at 0.01: 0.0102
    // kept unscaled).
    double share = 1.0;
    if (countRegion_ && stats_.trianglesIn > 0)
      share = std::min(1.0, double(trianglesInRegion_) / double(stats_.trianglesIn));
    gio.maxTriangles = std::max<int64_t>(std::llround(share * double(targetTriangles_)), 1);
  } else {
    gio.bound = opt_.maxError;
  }
  gio.stepTolerance = greedyStepTolerance(opt_.ratio > 0 ? opt_.predecimateRatioError : opt_.maxError);
  return fromGrid_ ? greedyInsertionFromGrid(grid_, out, gio) : greedyInsertionMesh(grid_, mesh_, out, gio);
}

TileMesh Simplifier::run(SimplifyStats* stats) {
  const bool bulkStage = opt_.method != SimplifyMethod::kPlainHeap && opt_.predecimate &&
                         int64_t(grid_.width) * grid_.height >= opt_.predecimateMinPixels;
  // From the grid: the grid mesh's triangle count and its first triangle's
  // first height, without the mesh.
  int64_t gridTriangles = 0;
  double firstZ = 0;
  if (fromGrid_ && bulkStage && grid_.width >= 3 && grid_.height >= 3) {
    std::size_t firstPixel = 0;
    gridTriangles = gridTriangleCount(grid_, &firstPixel);
    if (gridTriangles > 0) firstZ = double(grid_.z[firstPixel]);
  }
  if (fromGrid_ && gridTriangles == 0) {
    mesh_ = buildGridMesh(grid_);
    fromGrid_ = false;
  }
  stats_.trianglesIn = fromGrid_ ? gridTriangles : static_cast<int64_t>(mesh_.triangles.size());
  if (!fromGrid_ && (mesh_.triangles.empty() || grid_.width < 2 || grid_.height < 2)) {
    stats_.trianglesOut = stats_.trianglesIn;
    if (stats) *stats = stats_;
    return std::move(mesh_);
  }
  origin_ = {grid_.xs.front(), grid_.ys.back(), fromGrid_ ? firstZ : mesh_.positions[mesh_.triangles[0].v[0]].z};
  useColor_ = (fromGrid_ ? grid_.hasColors() : mesh_.hasColors()) && opt_.colorWeight > 0 &&
              opt_.method != SimplifyMethod::kPlainHeap;  // kGreedy: for its fallback to kImproved
  colorWeight2_ = opt_.colorWeight * opt_.colorWeight;
  // 1e-4 pixel: a triangle keeps its orientation when written with 1 um
  // precision (OBJ, VRML text), and never becomes a sliver in a viewer.
  minHeight_ = 1e-4 * std::min(frame_.dx, frame_.dy);
  const Rect& region = opt_.ratioRegion;
  countRegion_ = opt_.ratio > 0 && (std::isfinite(region.xmin) || std::isfinite(region.xmax) ||
                                    std::isfinite(region.ymin) || std::isfinite(region.ymax));
  int64_t trianglesInRegion = stats_.trianglesIn;
  if (countRegion_) {  // the pipeline's count of a tile's grid triangles
    if (fromGrid_) {
      trianglesInRegion = gridTrianglesInCore(grid_, region);
    } else {
      trianglesInRegion = 0;
      for (const Tri& t : mesh_.triangles) {
        const Vec3 &a = mesh_.positions[t.v[0]], &b = mesh_.positions[t.v[1]], &c = mesh_.positions[t.v[2]];
        trianglesInRegion += inCoreHalfOpen(region, (a.x + b.x + c.x) / 3.0, (a.y + b.y + c.y) / 3.0);
      }
    }
  }
  trianglesInRegion_ = trianglesInRegion;
  targetTriangles_ = opt_.ratio > 0 ? static_cast<int64_t>(std::llround(opt_.ratio * trianglesInRegion)) : 0;
  double tick = threadCpuSeconds();
  auto lap = [&](double* into) {
    const double now = threadCpuSeconds();
    *into += now - tick;
    tick = now;
  };
  if (opt_.method == SimplifyMethod::kGreedy) {
    TileMesh out;
    if (greedyOnly(&out)) {
      lap(&stats_.predecimateSeconds);
      stats_.trianglesAfterPredecimation = stats_.trianglesOut = static_cast<int64_t>(out.triangles.size());
      if (stats) *stats = stats_;
      return out;
    }
    opt_.method = SimplifyMethod::kImproved;  // a window greedy insertion cannot take
  }
  if (bulkStage) {
    PredecimateOptions po;
    po.bound = opt_.ratio > 0 ? opt_.predecimateRatioError : opt_.predecimateFraction * opt_.maxError;
    po.colorTolerance = useColor_ && opt_.ratio > 0 ? opt_.predecimateColorTolerance : 0.0;
    TileMesh coarse;
    GreedyInsertionOptions gio;
    gio.bound = po.bound;
    gio.minTriangles = targetTriangles_;
    gio.stepTolerance = greedyStepTolerance(po.bound);
    // Greedy insertion where the lattice is even (always at sampling 1), the
    // RTIN where it is not (a clipped last block when sampling); both read
    // the grid mesh from the grid when it was not built.
    bool made = false;
    if (po.bound > 0) {
      made = fromGrid_ ? greedyInsertionFromGrid(grid_, &coarse, gio)
                       : greedyInsertionMesh(grid_, mesh_, &coarse, gio);
      if (!made)
        made = fromGrid_ ? predecimateGrid(grid_, &coarse, po) : predecimateGridMesh(grid_, mesh_, &coarse, po);
    }
    if (made && static_cast<int64_t>(coarse.triangles.size()) >= targetTriangles_) {
      mesh_ = std::move(coarse);
      fromGrid_ = false;
      meshBound_ = po.bound;
      stats_.trianglesAfterPredecimation = static_cast<int64_t>(mesh_.triangles.size());
    } else if (fromGrid_) {  // the heap works on the grid mesh itself
      mesh_ = buildGridMesh(grid_);
      fromGrid_ = false;
    }
  }
  lap(&stats_.predecimateSeconds);
  const std::size_t n = mesh_.positions.size();
  aliveTriangles_ = static_cast<int64_t>(mesh_.triangles.size());
  triAlive_.assign(mesh_.triangles.size(), 1);
  keptEstimate_ = 0;
  for (uint32_t t = 0; t < mesh_.triangles.size(); ++t) addKept(t, +1);
  triError_.assign(mesh_.triangles.size(), TriError{});
  triStamp_.assign(mesh_.triangles.size(), 0);
  flipClock_ = 1;
  vertexChangedAt_.assign(n, 1);
  triVisitedAt_.assign(mesh_.triangles.size(), 0);
  flipRefusals_.assign(3 * mesh_.triangles.size(), FlipRefusal{});
  flipped_.assign(n, 0);
  witness_.assign(n, kNone);
  // Each vertex's first witness is its own pixel: removing a vertex that the
  // bulk stage inserted as the worst pixel of its triangle mostly fails there.
  for (uint32_t v = 0; v < n; ++v) {
    const Vec3& p = mesh_.positions[v];
    const int col = firstColumnAtLeast(grid_, frame_, p.x), row = firstRowAtMost(grid_, frame_, p.y);
    if (col < grid_.width && row < grid_.height && grid_.xs[col] == p.x && grid_.ys[row] == p.y)
      witness_[v] = uint32_t(grid_.index(col, row));
  }
  ownPixel_ = witness_;
  queued_.assign(n, 0);
  version_.assign(n, 0);
  vt_.build(mesh_.triangles, n);
  initQuadricsAndColors();
  evenLattice_ = evenlySpacedCentres(grid_);
  classifyVertices();
  segmentPlanarRegions();
  sizeBlockPlanes();
  lap(&stats_.setupSeconds);

  const bool ratioMode = opt_.ratio > 0;
  std::vector<double> bounds;
  if (opt_.method == SimplifyMethod::kPlainHeap) {
    bounds.push_back(ratioMode ? kInf : opt_.maxError);
  } else if (ratioMode) {
    // Doubling bounds from the bulk stage's own when it ran: the first heap
    // stage then checks no plan's unchanged triangles (every live one meets
    // it); from 0.05 m otherwise.
    double first = stats_.trianglesAfterPredecimation > 0 ? opt_.predecimateRatioError : 0.05;
    if (!(first > 0)) first = 0.05;
    for (double b = first; b < 200; b *= 2) bounds.push_back(b);
    bounds.push_back(kInf);
  } else {
    for (int k = 2; k >= 0; --k) bounds.push_back(opt_.maxError * std::pow(2.0, -k));
  }
  // Stages below the pre-decimation's bound would find (almost) nothing: the
  // RTIN triangles already use that much error.
  if (stats_.trianglesAfterPredecimation > 0) {
    const double pre = ratioMode ? opt_.predecimateRatioError : opt_.predecimateFraction * opt_.maxError;
    while (bounds.size() > 1 && bounds[1] <= pre) bounds.erase(bounds.begin());
  }
  // Ratio mode, with bulkFlipPasses (0 by default since session 15: they no
  // longer pay, see the option): error-driven flips over the bulk stage's
  // Delaunay mesh before the first heap stage. (In error mode the same
  // passes left more triangles on the real DSMs: Bresse 4.0k -> 4.1k,
  // Montpellier 19.4k -> 19.8k.)
  if (stats_.trianglesAfterPredecimation > 0 && opt_.ratio > 0) {
    for (int k = 0; k < opt_.bulkFlipPasses; ++k) {
      const int64_t f = flipPass();
      stats_.edgeFlips += f;
      if (f == 0) break;
    }
    lap(&stats_.flipSeconds);
  }
  for (double bound : bounds) {
    if (targetReached()) break;
    if (opt_.method == SimplifyMethod::kImproved) bucketStage(bound);
    lap(&stats_.bucketSeconds);
    if (targetReached()) break;
    heapStage(bound);
    lap(&stats_.heapSeconds);
    // Flips, then the heap again on the retriangulated mesh, while flips
    // make collapses possible.
    // Error mode: at the final bound only (the one the result must meet;
    // rounds at smaller bounds cost more than they save on the real DSMs).
    // Ratio mode: at every stage (the stage that reaches the target is not
    // known in advance).
    const int cycles = ratioMode ? opt_.ratioFlipCycles : (bound == bounds.back() ? opt_.flipCycles : 0);
    for (int cycle = 0; cycle < cycles && opt_.method == SimplifyMethod::kImproved && !targetReached(); ++cycle) {
      const int64_t before = aliveTriangles_;
      std::fill(flipped_.begin(), flipped_.end(), 0);
      int64_t flips = 0;
      for (int k = 0; k < opt_.flipPasses; ++k) {
        const int64_t f = flipPass();
        flips += f;
        if (f == 0) break;
      }
      stats_.edgeFlips += flips;
      lap(&stats_.flipSeconds);
      if (flips == 0) break;
      heapStage(bound, true);
      lap(&stats_.heapSeconds);
      // Another round only while they pay: each one re-tries the collapses
      // around every flipped edge.
      if (double(before - aliveTriangles_) < opt_.flipMinGain * double(before)) break;
    }
  }
  // Least-squares heights for the kept triangulation: in error mode with a
  // growth of 1 and the exact checks' margin, so that no pixel's error
  // exceeds the worst of its fans before nor the bound.
  if (opt_.method == SimplifyMethod::kImproved) {
    if (ratioMode) refitHeights(opt_.ratioRefitPasses, opt_.ratioRefitMaxGrowth, kInf);
    else refitHeights(opt_.errorRefitPasses, 1.0, opt_.maxError - 1e-9);
  }
  TileMesh out = compactResult();
  lap(&stats_.setupSeconds);
  stats_.trianglesOut = static_cast<int64_t>(out.triangles.size());
  if (stats) *stats = stats_;
  return out;
}

}  // namespace

TileMesh simplifyTile(const HeightGrid& grid, TileMesh gridMesh, const SimplifyOptions& options,
                      SimplifyStats* stats) {
  Simplifier s(grid, std::move(gridMesh), options);
  return s.run(stats);
}

TileMesh simplifyGrid(const HeightGrid& grid, const SimplifyOptions& options, SimplifyStats* stats) {
  Simplifier s(grid, options);
  return s.run(stats);
}

}  // namespace landmesh
