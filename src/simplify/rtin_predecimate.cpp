// Structured pre-decimation: an exact-error RTIN over power-of-two blocks.
//
// References:
// - W. Evans, D. Kirkpatrick, G. Townsend, "Right-triangulated irregular
//   networks", Algorithmica 30 (2001): the bintree of right isosceles
//   triangles on a (2^k + 1)^2 lattice and its conforming refinement.
// - V. Agafonkin, mapbox/martini (2019): bottom-up error propagation
//   through the hypotenuse midpoints, which makes a plain top-down
//   traversal produce a crack-free mesh.
// - Liu et al. (the seed paper, III.C): planar areas decimated in bulk
//   with a cheap test before the exact heap.
//
// What differs from martini:
// - the error of a bintree triangle is exact (every pixel centre under it,
//   against its plane, in the raster frame the rest of landmesh measures
//   in), so the result is bounded by construction, not estimated from the
//   midpoint; a triangle's error is only computed when no descendant is
//   already split (we only need "error > bound", with early exit);
// - any window size: the window is cut into aligned power-of-two squares,
//   squares touching nodata are quartered down to single cells, which keep
//   the grid mesh's triangles; every block corner is forced into the mesh,
//   and the split flags live on the shared lattice, so neighbouring blocks
//   of any sizes agree on every shared side point (no T-junction);
// - an optional colour test splits triangles whose pixels' colours leave
//   the linear interpolation of the corners' colours.
#include "landmesh/simplify/rtin_predecimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/core/triangle_raster.hpp"

namespace landmesh {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

struct LTri {
  uint16_t ax, ay, bx, by, cx, cy;  // hypotenuse a-b, right angle at c (lattice: column, row)
};

struct Block {
  int i0, j0, s;
};

// Bintree level of a triangle: 2a for an axis-parallel hypotenuse of length
// 2^a, 2a + 1 for a diagonal one spanning 2^a columns. Splittable iff >= 2.
int levelOf(const LTri& t) {
  const int dx = std::abs(int(t.bx) - int(t.ax)), dy = std::abs(int(t.by) - int(t.ay));
  const int d = std::max(dx, dy);
  int a = 0;
  while ((1 << a) < d) ++a;
  return dx != 0 && dy != 0 ? 2 * a + 1 : 2 * a;
}

class Rtin {
 public:
  Rtin(const HeightGrid& g, const PredecimateOptions& o) : g_(g), o_(o), w_(g.width), h_(g.height) {}

  // mesh null: the grid mesh of g is not built; its triangles and vertices
  // are read from the grid.
  bool run(const TileMesh* mesh, TileMesh* result, PredecimateStats* stats, std::vector<uint32_t>* kept);

 private:
  std::size_t pix(int i, int j) const { return static_cast<std::size_t>(j) * w_ + i; }
  int invalidIn(int i0, int j0, int i1, int j1) const {  // vertices [i0, i1] x [j0, j1]
    const int W = w_ + 1;
    return invalidSum_[(j1 + 1) * W + i1 + 1] - invalidSum_[j0 * W + i1 + 1] - invalidSum_[(j1 + 1) * W + i0] +
           invalidSum_[j0 * W + i0];
  }
  void addBlock(int i0, int j0, int s);
  void tile(int x0, int y0, int w, int h);
  void collect(const LTri& t);
  bool exceeds(const LTri& t);
  void emit(const LTri& t, std::vector<Tri>& out) const;

  const HeightGrid& g_;
  PredecimateOptions o_;
  int w_, h_;
  bool useColor_ = false;
  std::vector<int> invalidSum_;
  std::vector<uint32_t> vertexOf_;
  std::vector<uint8_t> needed_, rawCell_;
  std::vector<Block> blocks_;
  std::vector<std::vector<LTri>> levels_;
  PredecimateStats stats_;
};

void Rtin::addBlock(int i0, int j0, int s) {
  if (invalidIn(i0, j0, i0 + s, j0 + s) == 0) {
    blocks_.push_back({i0, j0, s});
    return;
  }
  if (s == 1) {
    rawCell_[static_cast<std::size_t>(j0) * (w_ - 1) + i0] = 1;
    ++stats_.rawCells;
    for (int dj = 0; dj <= 1; ++dj)
      for (int di = 0; di <= 1; ++di) needed_[pix(i0 + di, j0 + dj)] = 1;
    return;
  }
  const int h = s / 2;
  for (int q = 0; q < 4; ++q) addBlock(i0 + (q & 1) * h, j0 + (q >> 1) * h, h);
}

// Cells [x0, x0 + w) x [y0, y0 + h) into aligned power-of-two squares, the
// largest first (x0, y0 are multiples of every size used inside).
void Rtin::tile(int x0, int y0, int w, int h) {
  if (w <= 0 || h <= 0) return;
  int s = 1;
  while (s * 2 <= std::min({w, h, o_.maxBlock})) s *= 2;
  const int nx = w / s, ny = h / s;
  for (int by = 0; by < ny; ++by)
    for (int bx = 0; bx < nx; ++bx) addBlock(x0 + bx * s, y0 + by * s, s);
  tile(x0 + nx * s, y0, w - nx * s, ny * s);
  tile(x0, y0 + ny * s, w, h - ny * s);
}

void Rtin::collect(const LTri& t) {
  const int lv = levelOf(t);
  if (lv < 2) return;
  levels_[lv].push_back(t);
  const uint16_t mx = (t.ax + t.bx) / 2, my = (t.ay + t.by) / 2;
  collect({t.cx, t.cy, t.ax, t.ay, mx, my});
  collect({t.bx, t.by, t.cx, t.cy, mx, my});
}

// True when a pixel centre under the closed triangle is farther than the
// bound from its plane (or, with colour, off the colour interpolation).
bool Rtin::exceeds(const LTri& t) {
  const int px[3] = {t.ax, t.bx, t.cx}, py[3] = {t.ay, t.by, t.cy};
  Vec3 p[3];
  for (int k = 0; k < 3; ++k) p[k] = {g_.xs[px[k]], g_.ys[py[k]], double(g_.z[pix(px[k], py[k])])};
  const TrianglePlane plane = planeOf(p[0], p[1], p[2]);
  const double limit = o_.bound - 1e-9;
  const int64_t o = (int64_t(px[1] - px[0]) * (py[2] - py[0]) - int64_t(py[1] - py[0]) * (px[2] - px[0])) > 0 ? 1 : -1;
  // Colour as a linear function of the lattice position.
  double cg[3][3] = {};  // channel: value at p0, d/di, d/dj
  if (useColor_) {
    const double det = double(px[1] - px[0]) * (py[2] - py[0]) - double(py[1] - py[0]) * (px[2] - px[0]);
    const Rgb c[3] = {g_.colors[pix(px[0], py[0])], g_.colors[pix(px[1], py[1])], g_.colors[pix(px[2], py[2])]};
    for (int ch = 0; ch < 3; ++ch) {
      auto val = [&](const Rgb& r) { return ch == 0 ? r.r : (ch == 1 ? r.g : r.b); };
      const double c0 = val(c[0]), d1 = val(c[1]) - c0, d2 = val(c[2]) - c0;
      cg[ch][0] = c0;
      cg[ch][1] = (d1 * (py[2] - py[0]) - d2 * (py[1] - py[0])) / det;
      cg[ch][2] = (d2 * (px[1] - px[0]) - d1 * (px[2] - px[0])) / det;
    }
  }
  // Edges of a bintree triangle are axis-parallel or diagonal: the column
  // where one crosses a row is an exact integer.
  struct Edge { int64_t px, py, slope, side; bool horizontal; };
  Edge edges[3];
  for (int e = 0; e < 3; ++e) {
    const int64_t qx = px[(e + 1) % 3], qy = py[(e + 1) % 3], ex = qx - px[e], ey = qy - py[e];
    // Inside: o (ex (j - py) - ey (i - px)) >= 0.
    edges[e] = {px[e], py[e], ey != 0 ? ex / ey : 0, o * ey, ey == 0};
    if (ey == 0) edges[e].side = o * ex;
  }
  const int jlo = std::min({py[0], py[1], py[2]}), jhi = std::max({py[0], py[1], py[2]});
  for (int j = jlo; j <= jhi; ++j) {
    int64_t lo = 0, hi = w_ - 1;
    for (const Edge& e : edges) {
      if (e.horizontal) {
        if (e.side * (j - e.py) < 0) lo = 1, hi = 0;
        continue;
      }
      const int64_t xb = e.px + (j - e.py) * e.slope;  // side > 0: i <= xb
      if (e.side > 0) hi = std::min(hi, xb);
      else lo = std::max(lo, xb);
    }
    const double y = g_.ys[j];
    const float* zr = g_.z.data() + pix(0, j);
    stats_.exactPixelVisits += std::max<int64_t>(0, hi - lo + 1);
    for (int64_t i = lo; i <= hi; ++i)
      if (std::fabs(plane.at(g_.xs[i], y) - zr[i]) > limit) return true;
    if (useColor_) {
      const Rgb* cr = g_.colors.data() + pix(0, j);
      for (int64_t i = lo; i <= hi; ++i) {
        const double di = double(i - px[0]), dj = double(j - py[0]);
        const float v[3] = {cr[i].r, cr[i].g, cr[i].b};
        for (int ch = 0; ch < 3; ++ch)
          if (std::fabs(cg[ch][0] + cg[ch][1] * di + cg[ch][2] * dj - v[ch]) > o_.colorTolerance) return true;
      }
    }
  }
  return false;
}

void Rtin::emit(const LTri& t, std::vector<Tri>& out) const {
  if (levelOf(t) >= 2) {
    const uint16_t mx = (t.ax + t.bx) / 2, my = (t.ay + t.by) / 2;
    if (needed_[pix(mx, my)]) {
      emit({t.cx, t.cy, t.ax, t.ay, mx, my}, out);
      emit({t.bx, t.by, t.cx, t.cy, mx, my}, out);
      return;
    }
  }
  uint32_t a = vertexOf_[pix(t.ax, t.ay)], b = vertexOf_[pix(t.bx, t.by)], c = vertexOf_[pix(t.cx, t.cy)];
  // Lattice rows grow southwards: counter-clockwise seen from above is
  // clockwise in (column, row).
  const int64_t cr = int64_t(t.bx - t.ax) * (t.cy - t.ay) - int64_t(t.by - t.ay) * (t.cx - t.ax);
  if (cr > 0) std::swap(b, c);
  out.push_back({{a, b, c}});
}

bool Rtin::run(const TileMesh* mesh, TileMesh* result, PredecimateStats* stats, std::vector<uint32_t>* kept) {
  if (w_ < 3 || h_ < 3 || w_ > 65535 || h_ > 65535 || o_.maxBlock < 2) return false;
  if (int(g_.xs.size()) != w_ || int(g_.ys.size()) != h_ || g_.z.size() != std::size_t(w_) * h_) return false;
  // The mesh must be the grid mesh: one vertex per valid pixel, row-major.
  vertexOf_.assign(g_.z.size(), kNone);
  invalidSum_.assign(std::size_t(w_ + 1) * (h_ + 1), 0);
  uint32_t n = 0;
  for (int j = 0; j < h_; ++j) {
    int rowInvalid = 0;
    for (int i = 0; i < w_; ++i) {
      const float z = g_.z[pix(i, j)];
      if (std::isnan(z)) {
        ++rowInvalid;
      } else {
        if (mesh) {
          if (n >= mesh->positions.size()) return false;
          const Vec3& p = mesh->positions[n];
          if (p.x != g_.xs[i] || p.y != g_.ys[j] || p.z != double(z)) return false;
        }
        vertexOf_[pix(i, j)] = n++;
      }
      invalidSum_[std::size_t(j + 1) * (w_ + 1) + i + 1] = invalidSum_[std::size_t(j) * (w_ + 1) + i + 1] + rowInvalid;
    }
  }
  if (mesh && n != mesh->positions.size()) return false;
  // (buildGridMesh copies the grid's colours.)
  useColor_ = (!mesh || mesh->hasColors()) && g_.hasColors() && o_.colorTolerance > 0;

  // 1. Blocks; every block corner (and every corner of a nodata cell) forced.
  needed_.assign(g_.z.size(), 0);
  rawCell_.assign(std::size_t(w_ - 1) * (h_ - 1), 0);
  tile(0, 0, w_ - 1, h_ - 1);
  stats_.blocks = static_cast<int64_t>(blocks_.size());
  int maxLevel = 1;
  for (const Block& b : blocks_) {
    int k = 0;
    while ((1 << k) < b.s) ++k;
    maxLevel = std::max(maxLevel, 2 * k + 1);
    needed_[pix(b.i0, b.j0)] = needed_[pix(b.i0 + b.s, b.j0)] = 1;
    needed_[pix(b.i0, b.j0 + b.s)] = needed_[pix(b.i0 + b.s, b.j0 + b.s)] = 1;
  }
  // 2. The bintree triangles of every block, by level.
  levels_.assign(maxLevel + 1, {});
  auto tops = [](const Block& b, LTri out[2]) {
    const uint16_t i0 = uint16_t(b.i0), j0 = uint16_t(b.j0), i1 = uint16_t(b.i0 + b.s), j1 = uint16_t(b.j0 + b.s);
    out[0] = {i0, j0, i1, j1, i1, j0};
    out[1] = {i1, j1, i0, j0, i0, j1};
  };
  for (const Block& b : blocks_) {
    LTri t[2];
    tops(b, t);
    collect(t[0]);
    collect(t[1]);
  }
  // 3. Bottom-up: a midpoint is needed when a triangle split at it exceeds
  // the bound or has a needed child midpoint. All triangles of one level
  // (across blocks) are done before the next, so a side point shared by two
  // blocks is final before either block's parents read it.
  for (int lv = 2; lv <= maxLevel; ++lv) {
    for (const LTri& t : levels_[lv]) {
      uint8_t& m = needed_[pix((t.ax + t.bx) / 2, (t.ay + t.by) / 2)];
      if (m) continue;
      if (lv >= 3 && (needed_[pix((t.cx + t.ax) / 2, (t.cy + t.ay) / 2)] ||
                      needed_[pix((t.bx + t.cx) / 2, (t.by + t.cy) / 2)])) {
        m = 1;
        continue;
      }
      if (o_.bound < INFINITY && exceeds(t)) m = 1;
    }
  }
  levels_.clear();
  levels_.shrink_to_fit();
  // 4. Top-down emission; nodata cells keep the grid mesh's triangles.
  std::vector<Tri> tris;
  for (const Block& b : blocks_) {
    LTri t[2];
    tops(b, t);
    emit(t[0], tris);
    emit(t[1], tris);
  }
  if (stats_.rawCells > 0) {  // the grid mesh's triangles in those cells
    const uint32_t w = uint32_t(w_);
    forEachGridTriangle(g_, [&](const Tri& t, const std::array<uint32_t, 3>& p) {
      const int ci = int(std::min({p[0] % w, p[1] % w, p[2] % w}));
      const int cj = int(std::min({p[0] / w, p[1] / w, p[2] / w}));
      if (ci < w_ - 1 && cj < h_ - 1 && rawCell_[std::size_t(cj) * (w_ - 1) + ci]) tris.push_back(t);
    });
  }
  // 5. Keep the used vertices, in their order.
  if (mesh) {
    *result = keepUsedVertices(*mesh, std::move(tris), kept);
  } else {  // the grid mesh's vertex v is the v-th valid pixel
    std::vector<uint32_t> pixelOf(n);
    for (std::size_t k = 0; k < g_.z.size(); ++k)
      if (vertexOf_[k] != kNone) pixelOf[vertexOf_[k]] = uint32_t(k);
    const std::size_t w = std::size_t(w_);
    *result = keepUsedVerticesOf(
        n, std::move(tris),
        [&](uint32_t v, TileMesh& out) {
          const std::size_t k = pixelOf[v];
          out.positions.push_back({g_.xs[k % w], g_.ys[k / w], double(g_.z[k])});
          if (g_.hasColors()) out.colors.push_back(g_.colors[k]);
        },
        kept);
  }
  if (stats) *stats = stats_;
  return true;
}

}  // namespace

bool predecimateGridMesh(const HeightGrid& grid, const TileMesh& gridMesh, TileMesh* out,
                         const PredecimateOptions& options, PredecimateStats* stats,
                         std::vector<uint32_t>* kept) {
  Rtin r(grid, options);
  return r.run(&gridMesh, out, stats, kept);
}

bool predecimateGrid(const HeightGrid& grid, TileMesh* out, const PredecimateOptions& options,
                     PredecimateStats* stats, std::vector<uint32_t>* kept) {
  Rtin r(grid, options);
  return r.run(nullptr, out, stats, kept);
}

}  // namespace landmesh
