#include "landmesh/stitch/refine_vertical_error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "landmesh/core/triangle_raster.hpp"

namespace landmesh {
namespace {

constexpr double kSnapMetres = 1e-6;  // below the writers' precision

uint64_t edgeKey(uint32_t a, uint32_t b) { return (uint64_t{a} << 32) | b; }

class Refiner {
 public:
  Refiner(TileMesh& mesh, const HeightGrid& grid, const Rect& region, double maxError, bool onlyAtRegionLines)
      : mesh_(mesh), grid_(grid), frame_(GridFrame::of(grid)), region_(region), maxError_(maxError),
        // The rasteriser visits centres up to 1e-6 pixel outside a triangle:
        // points that close to an edge or vertex count as on it.
        snap_(std::max(kSnapMetres, 2e-6 * std::max(frame_.dx, frame_.dy))),
        tried_(grid.z.size(), 0) {
    // Sized once (no rehashing while they fill).
    occupied_.reserve(mesh_.positions.size() + 64);
    owner_.reserve(3 * mesh_.triangles.size() + 64);
    for (const Vec3& p : mesh_.positions) occupied_.insert(xyKey(p));
    const double nearX = 1e-3 * frame_.dx, nearY = 1e-3 * frame_.dy;
    auto onLine = [&](uint32_t v) {
      const Vec3& p = mesh_.positions[v];
      return std::fabs(p.x - region_.xmin) <= nearX || std::fabs(p.x - region_.xmax) <= nearX ||
             std::fabs(p.y - region_.ymin) <= nearY || std::fabs(p.y - region_.ymax) <= nearY;
    };
    for (uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
      indexTriangle(t);
      const Tri& tri = mesh_.triangles[t];
      if (!onlyAtRegionLines || onLine(tri.v[0]) || onLine(tri.v[1]) || onLine(tri.v[2])) queue_.push_back(t);
    }
  }

  RefineStats run() {
    while (!queue_.empty()) {
      const uint32_t t = queue_.front();
      queue_.pop_front();
      refineTriangle(t);
    }
    return stats_;
  }

 private:
  void indexTriangle(uint32_t t) {
    const Tri& tri = mesh_.triangles[t];
    for (int e = 0; e < 3; ++e) owner_[edgeKey(tri.v[e], tri.v[(e + 1) % 3])] = t;
  }
  void unindexTriangle(uint32_t t) {
    const Tri& tri = mesh_.triangles[t];
    for (int e = 0; e < 3; ++e) owner_.erase(edgeKey(tri.v[e], tri.v[(e + 1) % 3]));
  }
  // Replaces triangle t by (a, b, c) and queues it.
  void setTriangle(uint32_t t, uint32_t a, uint32_t b, uint32_t c) {
    mesh_.triangles[t] = {{a, b, c}};
    indexTriangle(t);
    queue_.push_back(t);
  }
  uint32_t newTriangle(uint32_t a, uint32_t b, uint32_t c) {
    mesh_.triangles.push_back({{a, b, c}});
    const auto t = static_cast<uint32_t>(mesh_.triangles.size() - 1);
    indexTriangle(t);
    queue_.push_back(t);
    return t;
  }
  uint32_t addVertex(const Vec3& p) {
    occupied_.insert(xyKey(p));
    mesh_.positions.push_back(p);
    if (mesh_.hasColors()) mesh_.colors.push_back(mesh_.colors.front());
    ++stats_.inserted;
    return static_cast<uint32_t>(mesh_.positions.size() - 1);
  }

  // The worst violating pixel centre of triangle t that was not inserted
  // (or found unfixable) before, if any. Each pixel is tried at most twice,
  // which bounds the work by the pixel count whatever the input.
  bool worstViolation(uint32_t t, int* col, int* row) const {
    const Tri& tri = mesh_.triangles[t];
    const Vec3 &a = mesh_.positions[tri.v[0]], &b = mesh_.positions[tri.v[1]], &c = mesh_.positions[tri.v[2]];
    if (!(orient2d(a, b, c) > 0)) return false;
    const TrianglePlane plane = planeOf(a, b, c);
    double worst = maxError_;
    bool found = false;
    forEachPixelInTriangle(grid_, frame_, a, b, c, [&](int i, int j) {
      const float z = grid_.z[grid_.index(i, j)];
      const double x = grid_.xs[i], y = grid_.ys[j];
      if (std::isnan(z) || (tried_[grid_.index(i, j)] & 1) || x < region_.xmin || x > region_.xmax || y < region_.ymin ||
          y > region_.ymax)
        return true;
      const double d = std::fabs(plane.at(x, y) - z);
      if (d > worst) worst = d, *col = i, *row = j, found = true;
      return true;
    });
    return found;
  }

  void refineTriangle(uint32_t t) {
    int col = 0, row = 0;
    if (!worstViolation(t, &col, &row)) return;
    tried_[grid_.index(col, row)] |= 1;
    const Tri tri = mesh_.triangles[t];
    Vec3 p{grid_.xs[col], grid_.ys[row], static_cast<double>(grid_.z[grid_.index(col, row)])};
    const Vec3* v[3] = {&mesh_.positions[tri.v[0]], &mesh_.positions[tri.v[1]], &mesh_.positions[tri.v[2]]};
    for (const Vec3* q : v) {
      if (std::hypot(q->x - p.x, q->y - p.y) < snap_) {
        ++stats_.unfixable;
        queue_.push_back(t);  // its other pixels may still need a point
        return;
      }
    }
    // A vertex of another triangle already at this centre (on t's edge, a
    // T-junction the caller's mesh may have): a second one there would make
    // a degenerate triangle.
    if (occupied_.count(xyKey(p))) {
      ++stats_.unfixable;
      queue_.push_back(t);
      return;
    }
    // Distance of p to each edge (e: v[e] -> v[e+1]).
    // The nearest edge within snap_ (one p lies exactly on first: splitting
    // it keeps p at its centre, while a nearby edge would move it).
    int onEdge = -1;
    double nearest = INFINITY;
    for (int e = 0; e < 3; ++e) {
      const Vec3 &a = *v[e], &b = *v[(e + 1) % 3];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      const double dist = orient2d(a, b, p) / len;
      if (dist < snap_ && std::fabs(dist) < nearest) {
        nearest = std::fabs(dist);
        onEdge = e;
      }
    }
    if (onEdge < 0) {
      splitInThree(t, p);
      return;
    }
    splitEdge(t, onEdge, p, grid_.index(col, row));
  }

  // Replaces triangle t by three around p, which lies strictly inside it.
  void splitInThree(uint32_t t, const Vec3& p) {
    const Tri tri = mesh_.triangles[t];
    const uint32_t n = addVertex(p);
    unindexTriangle(t);
    setTriangle(t, tri.v[0], tri.v[1], n);
    newTriangle(tri.v[1], tri.v[2], n);
    newTriangle(tri.v[2], tri.v[0], n);
  }

  // Splits edge e of triangle t (and of its neighbour across it) at p, the
  // centre of grid pixel `pixel`, which is projected onto the edge when it
  // cannot stay at the centre; the pixel is then tried again (off the new
  // vertex by up to snap_, its error may still exceed the bound: the next
  // try reports it unfixable).
  void splitEdge(uint32_t t, int e, Vec3 p, std::size_t pixel) {
    const Tri tri = mesh_.triangles[t];
    const uint32_t a = tri.v[e], b = tri.v[(e + 1) % 3], c = tri.v[(e + 2) % 3];
    const Vec3 &pa = mesh_.positions[a], &pb = mesh_.positions[b];
    const double ex = pb.x - pa.x, ey = pb.y - pa.y;
    const double s = ((p.x - pa.x) * ex + (p.y - pa.y) * ey) / (ex * ex + ey * ey);
    if (!(s > 0 && s < 1)) {
      ++stats_.unfixable;
      queue_.push_back(t);
      return;
    }
    auto across = owner_.find(edgeKey(b, a));
    // An interior edge with p just beside it: p at its own centre, joined to
    // the four corners of the two triangles, when all four stay counter-
    // clockwise (a projected p would leave the centre's error at slope x
    // distance, unbounded on a steep surface).
    if (across != owner_.end() && orient2d(pa, pb, p) != 0) {
      const uint32_t u = across->second;
      const Tri ut = mesh_.triangles[u];
      uint32_t d = 0;
      for (int k = 0; k < 3; ++k)
        if (ut.v[k] != a && ut.v[k] != b) d = ut.v[k];
      const Vec3 &pc = mesh_.positions[c], &pd = mesh_.positions[d];
      if (orient2d(pa, p, pc) > 0 && orient2d(p, pb, pc) > 0 && orient2d(pb, p, pd) > 0 && orient2d(p, pa, pd) > 0) {
        const uint32_t n = addVertex(p);
        unindexTriangle(t);
        unindexTriangle(u);
        setTriangle(u, b, n, d);
        newTriangle(n, a, d);
        setTriangle(t, a, n, c);
        newTriangle(n, b, c);
        return;
      }
      // Otherwise p at its centre inside whichever of the two triangles
      // holds it strictly (three triangles; the one on edge a-b is thin but
      // counter-clockwise, and the centre's error is zero).
      const bool inT = orient2d(pa, pb, p) > 0;
      const uint32_t host = inT ? t : u;
      const Tri h = mesh_.triangles[host];
      const Vec3 &h0 = mesh_.positions[h.v[0]], &h1 = mesh_.positions[h.v[1]], &h2 = mesh_.positions[h.v[2]];
      if (orient2d(h0, h1, p) > 0 && orient2d(h1, h2, p) > 0 && orient2d(h2, h0, p) > 0) {
        splitInThree(host, p);
        if (!inT) queue_.push_back(t);  // t's other pixels
        return;
      }
    }
    // A boundary edge (nothing across, it cannot move) with p just inside
    // t: p at its centre, three triangles as above.
    if (across == owner_.end()) {
      const Vec3& pc = mesh_.positions[c];
      if (orient2d(pa, pb, p) > 0 && orient2d(pb, pc, p) > 0 && orient2d(pc, pa, p) > 0) {
        splitInThree(t, p);
        return;
      }
    }
    p.x = pa.x + s * ex;
    p.y = pa.y + s * ey;
    if (ex == 0) p.x = pa.x;  // keep axis-parallel edges exactly on their line
    if (ey == 0) p.y = pa.y;
    if (occupied_.count(xyKey(p))) {
      ++stats_.unfixable;
      queue_.push_back(t);
      return;
    }
    if (tried_[pixel] == 1) tried_[pixel] = 2;  // once more (once), now that a vertex stands beside it
    const uint32_t n = addVertex(p);
    unindexTriangle(t);
    if (across != owner_.end()) {
      const uint32_t u = across->second;
      const Tri ut = mesh_.triangles[u];
      uint32_t d = 0;
      for (int k = 0; k < 3; ++k)
        if (ut.v[k] != a && ut.v[k] != b) d = ut.v[k];
      unindexTriangle(u);
      setTriangle(u, b, n, d);
      newTriangle(n, a, d);
    }
    setTriangle(t, a, n, c);
    newTriangle(n, b, c);
  }

  TileMesh& mesh_;
  const HeightGrid& grid_;
  GridFrame frame_;
  Rect region_;
  double maxError_;
  double snap_;
  // Per grid pixel: 0 not tried, 1 tried (inserted or found unfixable), 2
  // to be tried once more (a vertex put beside it), 3 tried twice.
  std::vector<uint8_t> tried_;
  std::unordered_map<uint64_t, uint32_t> owner_;  // directed edge -> triangle
  // Exact (x, y) of every vertex (z = 0).
  static Vec3 xyKey(const Vec3& p) { return {p.x, p.y, 0}; }
  std::unordered_set<Vec3, PositionHash> occupied_;
  std::deque<uint32_t> queue_;
  RefineStats stats_;
};

}  // namespace

RefineStats refineToMaxError(TileMesh& mesh, const HeightGrid& grid, const Rect& region, double maxError,
                             bool onlyAtRegionLines) {
  if (mesh.triangles.empty() || grid.width < 1 || grid.height < 1) return {};
  return Refiner(mesh, grid, region, maxError, onlyAtRegionLines).run();
}

}  // namespace landmesh
