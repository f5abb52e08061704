// Greedy insertion over the pixel lattice, from the coarsest RTIN.
//
// References:
// - M. Garland, P. S. Heckbert, "Fast Polygonal Approximation of Terrains
//   and Height Fields", CMU-CS-95-181 (1995): insert the worst point of the
//   worst triangle, keep a candidate per triangle, rescan only the
//   triangles that changed, Delaunay by Lawson flips.
// - M. Fogleman, hmm (2019) and V. Agafonkin, delatin (2020): the same
//   greedy insertion for height maps, with a heap of triangles.
//
// What differs here:
// - a window without nodata starts, as in those, from two triangles over
//   its corners, or (GreedyInsertionOptions::startBlock) two per block of
//   a lattice clipped at the right and bottom borders; a window with nodata
//   starts from the coarsest RTIN of rtin_predecimate (two triangles per
//   power-of-two block, the grid mesh's own cells next to nodata), so holes
//   keep their exact outline and their boundary vertices. Either way the
//   window's border lines stay straight. (An RTIN start without nodata
//   would put the vertices of its power-of-two strips along the right and
//   bottom borders, which the heap then has to remove again);
// - every predicate (orientation, in-circle, which pixels a triangle
//   covers) is exact integer arithmetic on the (column, row) lattice, so no
//   triangle can degenerate or flip and a pixel on an edge is split onto
//   that edge instead of making a sliver;
// - errors are measured in the raster frame with the same plane as
//   measureVerticalError, over the closed triangle.
#include "landmesh/simplify/greedy_insertion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <vector>

#include "landmesh/simplify/rtin_predecimate.hpp"
#include "landmesh/core/triangle_raster.hpp"

namespace landmesh {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr double kErrorFloor = 1e-7;  // metres: pixel errors at most this are rounding
// Triangles of more pixels than this are scanned on a sub-lattice first (see scan).
constexpr int64_t kSampledArea = 1024;
constexpr int kSampleStride = 4;

int64_t floorDiv(int64_t a, int64_t b) {  // (without a branch: the signs are data)
  const int64_t q = a / b, r = a % b;
  return q - ((r != 0) & ((r < 0) != (b < 0)));
}
int64_t ceilDiv(int64_t a, int64_t b) { return -floorDiv(-a, b); }

// Lattice point: X = column, Y = -row (so counter-clockwise seen from above
// is counter-clockwise in (X, Y)).
struct LPoint {
  int32_t x, y;
};

int64_t orient(LPoint a, LPoint b, LPoint c) {
  return int64_t(b.x - a.x) * (c.y - a.y) - int64_t(b.y - a.y) * (c.x - a.x);
}

// > 0 when d is strictly inside the circle through the counter-clockwise
// triangle (a, b, c).
bool inCircle(LPoint a, LPoint b, LPoint c, LPoint d) {
  const int64_t adx = a.x - d.x, ady = a.y - d.y, bdx = b.x - d.x, bdy = b.y - d.y, cdx = c.x - d.x, cdy = c.y - d.y;
  const __int128 al = __int128(adx * adx + ady * ady), bl = __int128(bdx * bdx + bdy * bdy),
                 cl = __int128(cdx * cdx + cdy * cdy);
  const __int128 det = al * (bdx * cdy - bdy * cdx) - bl * (adx * cdy - ady * cdx) + cl * (adx * bdy - ady * bdx);
  return det > 0;
}

struct Tri3 {
  uint32_t v[3];
  uint32_t n[3];  // n[k]: the triangle across edge v[k] -> v[k+1], or kNone
};

// Which corner of t vertex v is (v must be one), without a branch: it is
// data-dependent where the insertions and flips look it up.
int cornerOf(const Tri3& t, uint32_t v) { return (t.v[1] == v) + 2 * (t.v[2] == v); }

struct Entry {
  double err;
  uint32_t tri, stamp;
  bool operator<(const Entry& o) const { return err != o.err ? err < o.err : tri > o.tri; }
};

class GreedyInserter {
 public:
  GreedyInserter(const HeightGrid& g, const GreedyInsertionOptions& o)
      : g_(g), o_(o), limit_(o.bound - 1e-9), w_(g.width), h_(g.height) {}
  // gridMesh null: the grid mesh of g is not built, it is read from the grid.
  bool run(const TileMesh* gridMesh, TileMesh* out, GreedyInsertionStats* stats, std::vector<uint32_t>* kept);

 private:
  LPoint lp(uint32_t v) const { return {int32_t(vpix_[v] % uint32_t(w_)), -int32_t(vpix_[v] / uint32_t(w_))}; }
  bool startTriangulation(const TileMesh* gridMesh, TileMesh* coarse, std::vector<uint32_t>* kept) const;
  uint32_t addVertex(uint32_t pixel);
  struct Worst {
    double err = 0;          // metres
    uint32_t pixel = kNone;  // grid index, kNone when no pixel is off the plane
  };
  void scan(uint32_t t);
  template <int Stride>
  Worst scanRows(const LPoint* p);
  void touch(uint32_t t);
  void link(uint32_t t, uint32_t oldNeighbour, uint32_t newNeighbour);
  void rotateTo(uint32_t t, int k);
  void insert(uint32_t t, uint32_t pixel);
  void legalize(uint32_t t, int depth = 0);  // edge 0 of t, whose apex v[2] is the new point
  double height(uint32_t v) const { return double(g_.z[vpix_[v]]); }  // metres
  // The triangles around a new point: marked for rescanning, then their outer
  // edges (edge 0) legalized.
  void settle(std::initializer_list<uint32_t> around) {
    for (uint32_t t : around) touch(t);
    for (uint32_t t : around) legalize(t);
  }

  const HeightGrid& g_;
  GreedyInsertionOptions o_;
  double limit_;  // metres: an error above it is over the bound (a nanometre under it: rounding)
  int w_, h_;
  std::vector<uint32_t> vpix_;         // vertex -> pixel index
  std::vector<uint32_t> vertexOfPix_;  // pixel -> vertex or kNone
  std::vector<Tri3> t_;
  std::vector<double> err_;
  std::vector<uint32_t> cand_, stamp_, touched_;
  std::vector<uint32_t> changed_;
  std::vector<Entry> heap_;
  uint32_t epoch_ = 1;
  GreedyInsertionStats stats_;
};

uint32_t GreedyInserter::addVertex(uint32_t pixel) {
  const uint32_t v = uint32_t(vpix_.size());
  vpix_.push_back(pixel);
  vertexOfPix_[pixel] = v;
  return v;
}

void GreedyInserter::touch(uint32_t t) {
  if (t >= touched_.size()) touched_.resize(t + 1, 0);
  if (touched_[t] == epoch_) return;
  touched_[t] = epoch_;
  changed_.push_back(t);
}

void GreedyInserter::link(uint32_t t, uint32_t oldNeighbour, uint32_t newNeighbour) {
  if (t == kNone) return;
  // oldNeighbour (a triangle, never kNone) is across exactly one edge of t.
  for (uint32_t& n : t_[t].n) n = n == oldNeighbour ? newNeighbour : n;
}

void GreedyInserter::rotateTo(uint32_t t, int k) {
  Tri3& x = t_[t];
  if (k == 0) return;
  const Tri3 o = x;
  for (int i = 0; i < 3; ++i) {
    x.v[i] = o.v[(i + k) % 3];
    x.n[i] = o.n[(i + k) % 3];
  }
}

// The worst valid pixel centre in the closed triangle: rows by exact lattice
// edge functions, heights against the triangle's plane in the raster frame.
// A triangle of more than kSampledArea pixels is first scanned on every
// kSampleStride-th row and column of the window (the lattice's multiples):
// when that finds a pixel off by more than the bound, it is the triangle's
// candidate (a lower bound of its error, near its worst: the triangle is
// split there all the same); else the triangle is scanned in full. So
// every triangle still in the mesh when the insertions stop was scanned in
// full (the bound holds exactly), and the first, large triangles, which
// every insertion splits and rescans, cost a sixteenth.
void GreedyInserter::scan(uint32_t t) {
  const Tri3& tr = t_[t];
  const LPoint p[3] = {lp(tr.v[0]), lp(tr.v[1]), lp(tr.v[2])};
  const int64_t area2 = orient(p[0], p[1], p[2]);
  Worst worst;
  if (area2 > 2 * kSampledArea) worst = scanRows<kSampleStride>(p);
  if (!(worst.err > limit_)) worst = scanRows<1>(p);
  if (t >= err_.size()) {
    err_.resize(t + 1, 0);
    cand_.resize(t + 1, kNone);
    stamp_.resize(t + 1, 0);
  }
  err_[t] = worst.err;
  cand_[t] = worst.pixel;
  ++stamp_[t];
  // A triangle within the bound is never split (the insertions stop at the
  // first such top), so it stays out of the queue, which then holds only
  // the triangles still to be split (the pop order is that of (err, tri),
  // whatever else the queue holds). With a triangle floor or a curve to
  // record, triangles under the bound are split too.
  if (o_.minTriangles > 0 || o_.curveBounds || worst.err > limit_) {
    heap_.push_back({worst.err, t, stamp_[t]});
    std::push_heap(heap_.begin(), heap_.end());
  }
}

// One sloped edge a -> b of a counter-clockwise lattice triangle as a
// column bound of the rows y: inside means ey (X - ax) <= ex (y - ay), so
// X <= ax + floor(ex (y - ay) / ey) when the edge goes up (ey > 0, the
// east bound) and X >= ax - floor(ex (y - ay) / -ey) when it goes down (the
// west bound). The floor division is carried from row to row in exact
// integer steps (quotient and remainder), without a division per row.
struct EdgeWalk {
  int64_t ax = 0, quot = 0, rem = 0, den = 1, quotStep = 0, remStep = 0;
  bool east = false;
  EdgeWalk() = default;
  EdgeWalk(LPoint a, LPoint b, int32_t y, int stride) : ax(a.x), east(b.y > a.y) {
    const int64_t ex = b.x - a.x;
    den = east ? b.y - a.y : a.y - b.y;
    const int64_t r = ex * (y - a.y), step = ex * stride;
    quot = floorDiv(r, den);
    rem = r - quot * den;
    quotStep = floorDiv(step, den);
    remStep = step - quotStep * den;
  }
  int64_t bound() const {  // ax + quot east, ax - quot west (a conditional negation, no branch)
    const int64_t m = -int64_t(!east);
    return ax + ((quot ^ m) - m);
  }
  void next() {  // without a branch: the carry is data-dependent, half the rows of a sloped edge
    rem += remStep;
    const int64_t carry = rem >= den;
    rem -= carry * den;
    quot += quotStep + carry;
  }
};

// The worst valid pixel centre of the closed triangle p on the rows and
// columns that are multiples of Stride (1: every pixel centre), rows
// south to north, columns west to east (the first of equal maxima wins).
// A row of the triangle is bounded by the long edge (lowest to highest
// vertex) and by the short edge spanning it, the lower one below the
// middle vertex's row and the upper one from it (on that row both give the
// middle vertex's column exactly); the third edge's constraint holds on
// the whole row, so the columns are those of all three (and a horizontal
// edge never empties a row between the lowest and the highest vertex).
template <int Stride>
GreedyInserter::Worst GreedyInserter::scanRows(const LPoint* p) {
  Vec3 q[3];
  for (int k = 0; k < 3; ++k) {
    const int col = p[k].x, row = -p[k].y;
    q[k] = {g_.xs[col], g_.ys[row], double(g_.z[g_.index(col, row)])};
  }
  const TrianglePlane plane = planeOf(q[0], q[1], q[2]);
  // The corners from the lowest y (southmost) to the highest, and the edge
  // between two of them as the triangle runs it (counter-clockwise).
  int lo = 0, hi = 0;
  for (int k = 1; k < 3; ++k) {
    if (p[k].y < p[lo].y) lo = k;
    if (p[k].y > p[hi].y) hi = k;
  }
  if (lo == hi) return {};  // a horizontal line: no triangle (the lattice keeps them non-degenerate)
  const int mid = 3 - lo - hi;
  auto walk = [&](int u, int v, int32_t y) {  // the edge joining corners u, v, in the triangle's direction
    return (v == (u + 1) % 3) ? EdgeWalk(p[u], p[v], y, Stride) : EdgeWalk(p[v], p[u], y, Stride);
  };
  const int32_t ymin = int32_t(ceilDiv(p[lo].y, Stride) * Stride), ymax = p[hi].y, ymid = p[mid].y;
  // The upper short edge from the middle row on, unless it is horizontal.
  const bool upperFromMid = ymid < ymax;
  EdgeWalk longEdge = walk(lo, hi, ymin);
  EdgeWalk shortEdge;
  bool onUpper = upperFromMid && ymin >= ymid;
  if (onUpper || p[lo].y == ymid) {  // (the lower short edge is horizontal: the upper one from the start)
    shortEdge = walk(mid, hi, ymin);
    onUpper = true;
  } else {
    shortEdge = walk(lo, mid, ymin);
  }
  // The rows below the middle vertex's on the lower short edge, the others
  // on the upper one (two loops: no per-row test of which). The best row is
  // kept without a branch (the first row of the largest error: the loops
  // run south to north) and searched for its first pixel at the end.
  double best = 0;
  int bestRow = -1, bestC0 = 0, bestC1 = -1;
  double bestBase = 0;
  const double* xs = g_.xs.data();
  auto rows = [&](int32_t yFrom, int32_t yTo, EdgeWalk& shortEdge) {
    for (int32_t y = yFrom; y <= yTo; y += Stride) {
      const int64_t b1 = longEdge.bound(), b2 = shortEdge.bound();
      const int64_t west = longEdge.east ? b2 : b1, east = longEdge.east ? b1 : b2;
      longEdge.next();
      shortEdge.next();
      if (west > east) continue;
      const int row = -y;
      const int c0 = int(ceilDiv(std::max<int64_t>(west, 0), Stride) * Stride), c1 = int(std::min<int64_t>(east, w_ - 1));
      if (c0 > c1) continue;
      const float* zr = g_.z.data() + std::size_t(row) * w_;
      const double base = plane.z + plane.gy * (g_.ys[row] - plane.y) - plane.gx * plane.x;
      double rowBest = 0;
      if constexpr (Stride == 1) {
        rowBest = rowMaxDeviation(xs, zr, c0, c1, base, plane.gx);
      } else {
        for (int c = c0; c <= c1; c += Stride) {
          const double d = std::fabs(base + plane.gx * xs[c] - double(zr[c]));
          rowBest = d > rowBest ? d : rowBest;
        }
      }
      stats_.pixelVisits += (c1 - c0) / Stride + 1;
      const bool better = rowBest > best;
      best = better ? rowBest : best;
      bestRow = better ? row : bestRow;
      bestC0 = better ? c0 : bestC0;
      bestC1 = better ? c1 : bestC1;
      bestBase = better ? base : bestBase;
    }
  };
  // The first row on the upper edge: the first of ymin, ymin + Stride, ...
  // at or above the middle vertex (none when the upper edge is horizontal).
  int32_t yUpper = ymax + Stride;
  if (onUpper) yUpper = ymin;
  else if (upperFromMid) yUpper = ymin + int32_t(ceilDiv(ymid - ymin, Stride)) * Stride;
  rows(ymin, std::min(ymax, yUpper - Stride), shortEdge);
  if (yUpper <= ymax) {
    if (!onUpper) shortEdge = walk(mid, hi, yUpper);
    rows(yUpper, ymax, shortEdge);
  }
  uint32_t bestPix = kNone;
  if (bestRow >= 0) {  // its first pixel (the row kernel's per-pixel value bit for bit: one matches)
    const float* zr = g_.z.data() + std::size_t(bestRow) * w_;
    for (int c = bestC0; c <= bestC1; c += Stride)
      if (std::fabs(bestBase + plane.gx * xs[c] - double(zr[c])) == best) {
        bestPix = uint32_t(std::size_t(bestRow) * w_ + c);
        break;
      }
  }
  return {best, bestPix};
}

// Lawson flip of edge 0 of t (apex v[2] = the new point) while the vertex
// across it lies inside t's circumcircle and the quadrilateral is convex,
// but for the height steps of GreedyInsertionOptions::stepTolerance.
void GreedyInserter::legalize(uint32_t t, int depth) {
  const uint32_t u = t_[t].n[0];
  if (u == kNone) return;
  const uint32_t a = t_[t].v[0], b = t_[t].v[1], P = t_[t].v[2];
  const int f = cornerOf(t_[u], b);  // u has edge b -> a
  rotateTo(u, f);
  const uint32_t d = t_[u].v[2];
  const LPoint la = lp(a), lb = lp(b), lP = lp(P), ld = lp(d);
  const double steeper = std::fabs(height(P) - height(d)) - std::fabs(height(a) - height(b));
  const bool acrossStep = steeper < -o_.stepTolerance && depth < GreedyInsertionOptions::kMaxStepFlipDepth;
  if (!acrossStep && !inCircle(la, lb, lP, ld)) return;
  if (orient(lP, la, ld) <= 0 || orient(lP, ld, lb) <= 0) return;
  if (!acrossStep && steeper > o_.stepTolerance) {
    ++stats_.refusedFlips;
    return;
  }
  stats_.stepFlips += acrossStep;
  // t = (a, b, P), u = (b, a, d) -> t = (P, a, d), u = (P, d, b).
  const uint32_t nbP = t_[t].n[1], nPa = t_[t].n[2];
  const uint32_t nad = t_[u].n[1], ndb = t_[u].n[2];
  t_[t] = Tri3{{P, a, d}, {nPa, nad, u}};
  t_[u] = Tri3{{P, d, b}, {t, ndb, nbP}};
  link(nad, u, t);
  link(nbP, t, u);
  ++stats_.flips;
  touch(t);
  touch(u);
  rotateTo(t, 1);  // edge a -> d first, apex P
  legalize(t, depth + 1);
  rotateTo(u, 1);  // edge d -> b first, apex P
  legalize(u, depth + 1);
}

void GreedyInserter::insert(uint32_t t, uint32_t pixel) {
  const uint32_t P = addVertex(pixel);
  const LPoint lP = lp(P);
  int64_t o[3];
  for (int k = 0; k < 3; ++k) o[k] = orient(lp(t_[t].v[k]), lp(t_[t].v[(k + 1) % 3]), lP);
  const int zeros = (o[0] == 0) + (o[1] == 0) + (o[2] == 0);
  ++epoch_;
  changed_.clear();
  if (zeros == 0) {
    const Tri3 x = t_[t];
    const uint32_t t1 = uint32_t(t_.size()), t2 = t1 + 1;
    t_[t] = Tri3{{x.v[0], x.v[1], P}, {x.n[0], t1, t2}};
    t_.push_back(Tri3{{x.v[1], x.v[2], P}, {x.n[1], t2, t}});
    t_.push_back(Tri3{{x.v[2], x.v[0], P}, {x.n[2], t, t1}});
    link(x.n[1], t, t1);
    link(x.n[2], t, t2);
    settle({t, t1, t2});
  } else {
    // On edge k: split t and the triangle across that edge.
    int k = o[0] == 0 ? 0 : o[1] == 0 ? 1 : 2;
    rotateTo(t, k);  // edge a -> b holds P
    const Tri3 x = t_[t];
    const uint32_t a = x.v[0], b = x.v[1], c = x.v[2];
    const uint32_t u = x.n[0];
    const uint32_t tB = uint32_t(t_.size());
    if (u == kNone) {
      t_[t] = Tri3{{c, a, P}, {x.n[2], kNone, tB}};
      t_.push_back(Tri3{{b, c, P}, {x.n[1], t, kNone}});
      link(x.n[1], t, tB);
      settle({t, tB});
    } else {
      const int f = cornerOf(t_[u], b);
      rotateTo(u, f);  // u = (b, a, d)
      const Tri3 y = t_[u];
      const uint32_t d = y.v[2];
      const uint32_t uB = tB + 1;
      // t = (c, a, P), tB = (b, c, P), u = (a, d, P), uB = (d, b, P): edge 0
      // of each is the outer edge, apex P.
      t_[t] = Tri3{{c, a, P}, {x.n[2], u, tB}};
      t_.push_back(Tri3{{b, c, P}, {x.n[1], t, uB}});
      t_[u] = Tri3{{a, d, P}, {y.n[1], uB, t}};
      t_.push_back(Tri3{{d, b, P}, {y.n[2], tB, u}});
      link(x.n[1], t, tB);
      link(y.n[2], u, uB);
      settle({t, tB, u, uB});
    }
  }
  ++stats_.insertions;
  for (uint32_t c : changed_) scan(c);
}

// The triangulation the insertions start from: two triangles over the
// corners (or per start block) when every pixel is valid, else the
// coarsest RTIN (with blocks of at most the start block). Its vertices as
// grid mesh vertices in `kept`.
bool GreedyInserter::startTriangulation(const TileMesh* gridMesh, TileMesh* coarse, std::vector<uint32_t>* kept) const {
  const bool noNodata = gridMesh ? gridMesh->positions.size() == g_.z.size() &&
                                       gridMesh->triangles.size() == 2 * std::size_t(w_ - 1) * (h_ - 1)
                                 : std::none_of(g_.z.begin(), g_.z.end(), [](float z) { return std::isnan(z); });
  if (noNodata) {
    // No nodata: grid vertex = pixel, which the positions must show.
    for (int j = 0; gridMesh && j < h_; ++j)
      for (int i = 0; i < w_; ++i) {
        const std::size_t k = g_.index(i, j);
        const Vec3& p = gridMesh->positions[k];
        if (p.x != g_.xs[i] || p.y != g_.ys[j] || p.z != double(g_.z[k])) return false;
      }
    // Vertices 0 NW, 1 NE, 2 SW, 3 SE; counter-clockwise seen from above
    // (row grows southwards).
    const int step = o_.startBlock > 0 ? o_.startBlock : std::max(w_, h_);
    auto lines = [step](int n) {
      std::vector<uint32_t> at;
      for (int i = 0; i < n - 1; i += step) at.push_back(uint32_t(i));
      at.push_back(uint32_t(n - 1));
      return at;
    };
    const std::vector<uint32_t> cols = lines(w_), rows = lines(h_);
    const uint32_t nc = uint32_t(cols.size());
    kept->clear();
    for (uint32_t r : rows)
      for (uint32_t c : cols) kept->push_back(r * uint32_t(w_) + c);
    coarse->positions.clear();
    coarse->triangles.clear();
    for (uint32_t r = 0; r + 1 < rows.size(); ++r)
      for (uint32_t c = 0; c + 1 < nc; ++c) {
        const uint32_t nw = r * nc + c, ne = nw + 1, sw = nw + nc, se = sw + 1;
        coarse->triangles.push_back({{nw, sw, se}});
        coarse->triangles.push_back({{nw, se, ne}});
      }
    return true;
  }
  PredecimateOptions po;
  po.bound = INFINITY;
  if (o_.startBlock > 0) po.maxBlock = o_.startBlock;
  return gridMesh ? predecimateGridMesh(g_, *gridMesh, coarse, po, nullptr, kept)
                  : predecimateGrid(g_, coarse, po, nullptr, kept);
}

bool GreedyInserter::run(const TileMesh* gridMesh, TileMesh* out, GreedyInsertionStats* stats,
                         std::vector<uint32_t>* kept) {
  if (w_ < 3 || h_ < 3 || w_ > 65535 || h_ > 65535) return false;
  if (int(g_.xs.size()) != w_ || int(g_.ys.size()) != h_) return false;
  // Errors below kErrorFloor are taken as rounding (an inserted pixel's own
  // error is not exactly 0): a tighter bound is left to the caller.
  if (!(limit_ >= kErrorFloor)) return false;
  // Evenly spaced centres: the lattice predicates then decide exactly what
  // the raster-frame ones would.
  if (!evenlySpacedCentres(g_)) return false;

  TileMesh coarse;
  std::vector<uint32_t> coarseKept;
  if (!startTriangulation(gridMesh, &coarse, &coarseKept)) return false;
  // Grid mesh vertex -> pixel (one vertex per valid pixel, row-major; the
  // same index where every pixel is valid, which the map then is not built
  // for).
  const bool allValid = std::none_of(g_.z.begin(), g_.z.end(), [](float z) { return std::isnan(z); });
  std::vector<uint32_t> pixOfGridVertex;
  if (!allValid) {
    pixOfGridVertex.reserve(g_.z.size());
    for (std::size_t k = 0; k < g_.z.size(); ++k)
      if (!std::isnan(g_.z[k])) pixOfGridVertex.push_back(uint32_t(k));
  }
  vertexOfPix_.assign(g_.z.size(), kNone);
  for (uint32_t gv : coarseKept) addVertex(allValid ? gv : pixOfGridVertex[gv]);

  // Adjacency by sorting directed edges on their undirected key.
  const std::size_t nt = coarse.triangles.size();
  t_.resize(nt);
  struct HalfEdge {
    uint64_t key;
    uint32_t tri, k;
  };
  std::vector<HalfEdge> edges;
  edges.reserve(nt * 3);
  for (uint32_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      t_[t].v[k] = coarse.triangles[t].v[k];
      t_[t].n[k] = kNone;
    }
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = t_[t].v[k], b = t_[t].v[(k + 1) % 3];
      edges.push_back({std::min(a, b) << 32 | std::max(a, b), t, uint32_t(k)});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& a, const HalfEdge& b) {
    return a.key != b.key ? a.key < b.key : a.tri < b.tri;
  });
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 2) {  // manifold interior edge (a non-manifold one stays a boundary)
      t_[edges[i].tri].n[edges[i].k] = edges[i + 1].tri;
      t_[edges[i + 1].tri].n[edges[i + 1].k] = edges[i].tri;
    }
    i = j;
  }
  edges = {};
  stats_.startTriangles = int64_t(nt);

  for (uint32_t t = 0; t < nt; ++t) scan(t);
  const std::vector<double> noCurve;
  const std::vector<double>& curve = o_.curveBounds ? *o_.curveBounds : noCurve;
  stats_.curveTriangles.assign(curve.size(), -1);
  std::size_t nextOnCurve = 0;
  while (!heap_.empty()) {
    const Entry top = heap_.front();
    if (top.stamp != stamp_[top.tri]) {
      std::pop_heap(heap_.begin(), heap_.end());
      heap_.pop_back();
      continue;
    }
    for (; nextOnCurve < curve.size() && top.err <= curve[nextOnCurve]; ++nextOnCurve)
      stats_.curveTriangles[nextOnCurve] = int64_t(t_.size());
    if (top.err <= (int64_t(t_.size()) < o_.minTriangles ? kErrorFloor : limit_)) break;
    if (o_.maxTriangles > 0 && int64_t(t_.size()) >= o_.maxTriangles) break;
    if (o_.maxAddedTriangles > 0 && int64_t(t_.size()) - stats_.startTriangles >= o_.maxAddedTriangles) break;
    std::pop_heap(heap_.begin(), heap_.end());
    heap_.pop_back();
    const uint32_t pixel = cand_[top.tri];
    if (pixel == kNone || vertexOfPix_[pixel] != kNone) {  // cannot happen above kErrorFloor
      err_[top.tri] = 0;
      continue;
    }
    insert(top.tri, pixel);
  }
  // The insertions stopped at a live entry on top (the largest of all) or
  // at an empty queue (every triangle within the bound, out of the queue).
  stats_.maxError = heap_.empty() ? 0.0 : heap_.front().err;
  if (heap_.empty())
    for (uint32_t t = 0; t < t_.size(); ++t) stats_.maxError = std::max(stats_.maxError, err_[t]);
  for (; nextOnCurve < curve.size() && stats_.maxError <= curve[nextOnCurve]; ++nextOnCurve)
    stats_.curveTriangles[nextOnCurve] = int64_t(t_.size());

  // Output: the used grid vertices in grid order.
  std::vector<uint32_t> gridVertexOfPix;
  if (!allValid) {
    gridVertexOfPix.assign(g_.z.size(), kNone);
    for (uint32_t gv = 0; gv < pixOfGridVertex.size(); ++gv) gridVertexOfPix[pixOfGridVertex[gv]] = gv;
  }
  std::vector<uint32_t> order(vpix_.size());
  for (uint32_t v = 0; v < order.size(); ++v) order[v] = v;
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return vpix_[a] < vpix_[b]; });
  std::vector<uint32_t> newIndex(vpix_.size());
  TileMesh result;
  result.positions.reserve(order.size());
  if (kept) kept->clear();
  for (uint32_t v : order) {
    const uint32_t gv = allValid ? vpix_[v] : gridVertexOfPix[vpix_[v]];
    newIndex[v] = uint32_t(result.positions.size());
    if (gridMesh) {
      result.positions.push_back(gridMesh->positions[gv]);
      if (gridMesh->hasColors()) result.colors.push_back(gridMesh->colors[gv]);
    } else {  // as buildGridMesh would place it
      const uint32_t k = vpix_[v];
      result.positions.push_back({g_.xs[k % uint32_t(w_)], g_.ys[k / uint32_t(w_)], double(g_.z[k])});
      if (g_.hasColors()) result.colors.push_back(g_.colors[k]);
    }
    if (kept) kept->push_back(gv);
  }
  result.triangles.reserve(t_.size());
  for (const Tri3& t : t_) result.triangles.push_back({{newIndex[t.v[0]], newIndex[t.v[1]], newIndex[t.v[2]]}});
  *out = std::move(result);
  if (stats) *stats = stats_;
  return true;
}

}  // namespace

bool greedyInsertionMesh(const HeightGrid& grid, const TileMesh& gridMesh, TileMesh* out,
                         const GreedyInsertionOptions& options, GreedyInsertionStats* stats,
                         std::vector<uint32_t>* kept) {
  GreedyInserter gi(grid, options);
  return gi.run(&gridMesh, out, stats, kept);
}

bool greedyInsertionFromGrid(const HeightGrid& grid, TileMesh* out, const GreedyInsertionOptions& options,
                             GreedyInsertionStats* stats, std::vector<uint32_t>* kept) {
  GreedyInserter gi(grid, options);
  return gi.run(nullptr, out, stats, kept);
}

}  // namespace landmesh
