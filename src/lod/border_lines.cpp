#include "landmesh/lod/border_lines.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>

namespace landmesh {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

uint64_t edgeKey(uint32_t a, uint32_t b) { return (uint64_t{a} << 32) | b; }

class BorderSimplifier {
 public:
  explicit BorderSimplifier(TileMesh& mesh) : mesh_(mesh) {
    const std::size_t n = mesh_.positions.size();
    out_.assign(n, kNone);
    in_.assign(n, kNone);
    manifold_.assign(n, 1);
    tris_.assign(n, {});
    alive_.assign(mesh_.triangles.size(), 1);
    std::unordered_map<uint64_t, uint32_t> directed;
    directed.reserve(mesh_.triangles.size() * 3);
    for (uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
      const Tri& tr = mesh_.triangles[t];
      for (int k = 0; k < 3; ++k) {
        directed.emplace(edgeKey(tr.v[k], tr.v[(k + 1) % 3]), t);
        tris_[tr.v[k]].push_back(t);
      }
    }
    // Boundary edges: a -> b without b -> a. Counter-clockwise triangles
    // give a counter-clockwise outer boundary.
    for (uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
      const Tri& tr = mesh_.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = tr.v[k], b = tr.v[(k + 1) % 3];
        if (directed.count(edgeKey(b, a))) continue;
        if (out_[a] != kNone) manifold_[a] = 0;
        if (in_[b] != kNone) manifold_[b] = 0;
        out_[a] = b;
        in_[b] = a;
      }
    }
  }

  // The lines, then (holeTolerance > 0) the hole outlines, then compact.
  void run(const std::vector<SeamLine>& lines, double tolerance, double holeTolerance) {
    simplifyLines(lines, tolerance);
    if (holeTolerance > 0) simplifyHoles(lines, holeTolerance, tolerance);
    compact();
  }

  BorderLineStats stats() const { return stats_; }

 private:
  void simplifyLines(const std::vector<SeamLine>& lines, double tolerance) {
    std::vector<uint32_t> drop;
    for (const SeamLine& line : lines) {
      // Chains: start where the boundary arrives on the line from off it.
      for (uint32_t s = 0; s < mesh_.positions.size(); ++s) {
        if (out_[s] == kNone || !onLine(line, s) || !onLine(line, out_[s])) continue;
        if (manifold_[s] && in_[s] != kNone && onLine(line, in_[s])) continue;  // not a chain start
        std::vector<uint32_t> chain{s};
        uint32_t v = out_[s];
        while (true) {
          chain.push_back(v);
          if (!manifold_[v] || out_[v] == kNone || !onLine(line, out_[v]) || out_[v] == s) break;
          v = out_[v];
        }
        ++stats_.chains;
        // Canonical order: increasing along the line (the neighbour walks it the other way).
        if (line.along(mesh_.positions[chain.front()]) > line.along(mesh_.positions[chain.back()]))
          std::reverse(chain.begin(), chain.end());
        std::vector<double> along(chain.size()), z(chain.size());
        for (std::size_t i = 0; i < chain.size(); ++i) {
          along[i] = line.along(mesh_.positions[chain[i]]);
          z[i] = mesh_.positions[chain[i]].z;
        }
        bool increasing = true;
        for (std::size_t i = 1; i < chain.size(); ++i) increasing = increasing && along[i] > along[i - 1];
        if (!increasing) continue;  // not a straight run (never for a valid mesh): keep it all
        const std::vector<std::size_t> keep = profileKeep(along, z, tolerance);
        std::vector<uint8_t> kept(chain.size(), 0);
        for (std::size_t i : keep) kept[i] = 1;
        for (std::size_t i = 1; i + 1 < chain.size(); ++i)
          if (!kept[i]) drop.push_back(chain[i]);
      }
    }
    for (uint32_t v : drop) {
      if (removeBorderVertex(v)) ++stats_.removed;
      else ++stats_.unremovable;
    }
  }

  // Hole outlines: boundary points on none of `lines`, each removed when
  // its outline stays within `tolerance` (seen from above) and `heightTolerance`
  // (vertically) of every point it stands for, and nothing of the mesh lies in
  // the triangle the new outline edge cuts off or adds.
  void simplifyHoles(const std::vector<SeamLine>& lines, double tolerance, double heightTolerance) {
    const std::size_t n = mesh_.positions.size();
    std::vector<uint8_t> onLines(n, 0), used(n, 0);
    for (uint32_t t = 0; t < mesh_.triangles.size(); ++t)
      if (alive_[t])
        for (uint32_t w : mesh_.triangles[t].v) used[w] = 1;
    for (uint32_t v = 0; v < n; ++v)
      for (const SeamLine& line : lines) onLines[v] = onLines[v] || onLine(line, v);
    // Vertices by x, for the emptiness test.
    std::vector<uint32_t> byX;
    for (uint32_t v = 0; v < n; ++v)
      if (used[v]) byX.push_back(v);
    std::sort(byX.begin(), byX.end(), [&](uint32_t a, uint32_t b) {
      return mesh_.positions[a].x < mesh_.positions[b].x || (mesh_.positions[a].x == mesh_.positions[b].x && a < b);
    });
    std::vector<std::vector<uint32_t>> stands(n);  // per boundary edge v -> out(v): the removed points it replaces
    for (int pass = 0; pass < 16; ++pass) {
      int64_t removed = 0;
      for (uint32_t v = 0; v < n; ++v) {
        if (!used[v] || onLines[v] || !manifold_[v] || out_[v] == kNone || in_[v] == kNone) continue;
        const uint32_t o = in_[v], k = out_[v];
        if (o == k || out_[k] == o) continue;  // keep at least a triangle of outline
        if (onLines[o] && onLines[k]) continue;  // the new edge could lie along a line the neighbour sees open
        std::vector<uint32_t> pts = stands[o];
        pts.push_back(v);
        pts.insert(pts.end(), stands[v].begin(), stands[v].end());
        if (!withinSegment(pts, o, k, tolerance, heightTolerance) || !nothingInside(byX, used, o, v, k)) continue;
        if (!removeBorderVertex(v)) continue;
        used[v] = 0;
        stands[o] = std::move(pts);
        stands[v].clear();
        ++removed;
        ++stats_.removedFromHoles;
      }
      if (removed == 0) break;
    }
  }

  bool onLine(const SeamLine& line, uint32_t v) const { return line.contains(mesh_.positions[v]); }

  // Is every point of `pts` within `tolerance` of segment a-b seen from
  // above, and within `heightTolerance` of its height there?
  bool withinSegment(const std::vector<uint32_t>& pts, uint32_t a, uint32_t b, double tolerance,
                     double heightTolerance) const {
    const Vec3 &pa = mesh_.positions[a], &pb = mesh_.positions[b];
    const double dx = pb.x - pa.x, dy = pb.y - pa.y, len2 = dx * dx + dy * dy;
    for (uint32_t w : pts) {
      const Vec3& p = mesh_.positions[w];
      const double t = len2 > 0 ? std::clamp(((p.x - pa.x) * dx + (p.y - pa.y) * dy) / len2, 0.0, 1.0) : 0.0;
      const double ex = pa.x + t * dx - p.x, ey = pa.y + t * dy - p.y;
      if (ex * ex + ey * ey > tolerance * tolerance) return false;
      if (std::fabs(pa.z + t * (pb.z - pa.z) - p.z) > heightTolerance) return false;
    }
    return true;
  }

  // No used vertex but a, v, b in the closed triangle (a, v, b) (either
  // orientation): then replacing a -> v -> b by a -> b overlaps nothing.
  bool nothingInside(const std::vector<uint32_t>& byX, const std::vector<uint8_t>& used, uint32_t a, uint32_t v,
                     uint32_t b) const {
    const Vec3 &pa = mesh_.positions[a], &pv = mesh_.positions[v], &pb = mesh_.positions[b];
    const double sign = orient2d(pa, pv, pb) >= 0 ? 1.0 : -1.0;
    const double xlo = std::min({pa.x, pv.x, pb.x}), xhi = std::max({pa.x, pv.x, pb.x});
    const double ylo = std::min({pa.y, pv.y, pb.y}), yhi = std::max({pa.y, pv.y, pb.y});
    auto it = std::lower_bound(byX.begin(), byX.end(), xlo,
                               [&](uint32_t w, double x) { return mesh_.positions[w].x < x; });
    for (; it != byX.end() && mesh_.positions[*it].x <= xhi; ++it) {
      const uint32_t w = *it;
      if (w == a || w == v || w == b || !used[w]) continue;
      const Vec3& p = mesh_.positions[w];
      if (p.y < ylo || p.y > yhi) continue;
      if (sign * orient2d(pa, pv, p) >= 0 && sign * orient2d(pv, pb, p) >= 0 && sign * orient2d(pb, pa, p) >= 0)
        return false;
    }
    return true;
  }

  // Triangulates v's star again without v. The star of a border point is a
  // fan v -> a = out(v), l1, ..., b = in(v); without v it is the simple
  // counter-clockwise polygon a, l1, ..., b closed by the border segment
  // b -> a, which ear clipping triangulates (shortest new edge first).
  bool removeBorderVertex(uint32_t v) {
    if (!manifold_[v] || out_[v] == kNone || in_[v] == kNone) return false;
    std::unordered_map<uint32_t, uint32_t> next;  // l -> the following link point around v
    std::vector<uint32_t> fan;
    for (uint32_t t : tris_[v]) {
      if (!alive_[t]) continue;
      const Tri& tr = mesh_.triangles[t];
      const int k = tr.v[0] == v ? 0 : (tr.v[1] == v ? 1 : 2);
      if (!next.emplace(tr.v[(k + 1) % 3], tr.v[(k + 2) % 3]).second) return false;
      fan.push_back(t);
    }
    std::vector<uint32_t> poly{out_[v]};
    while (poly.back() != in_[v]) {
      auto it = next.find(poly.back());
      if (it == next.end() || poly.size() > fan.size()) return false;
      poly.push_back(it->second);
    }
    if (poly.size() != fan.size() + 1 || poly.size() < 3) return false;
    std::vector<Tri> made;
    if (!earClip(poly, &made)) return false;
    for (uint32_t t : fan) alive_[t] = 0;
    for (const Tri& tr : made) {
      const uint32_t t = static_cast<uint32_t>(mesh_.triangles.size());
      mesh_.triangles.push_back(tr);
      alive_.push_back(1);
      for (uint32_t w : tr.v) tris_[w].push_back(t);
    }
    const uint32_t a = out_[v], b = in_[v];
    out_[b] = a;
    in_[a] = b;
    out_[v] = in_[v] = kNone;
    return true;
  }

  bool earClip(std::vector<uint32_t> poly, std::vector<Tri>* made) const {
    auto P = [&](uint32_t i) -> const Vec3& { return mesh_.positions[i]; };
    while (poly.size() > 3) {
      const std::size_t n = poly.size();
      std::size_t best = n;
      double bestLen = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        const uint32_t p = poly[(i + n - 1) % n], c = poly[i], q = poly[(i + 1) % n];
        if (!(orient2d(P(p), P(c), P(q)) > 0)) continue;
        bool empty = true;
        for (std::size_t j = 0; j < n && empty; ++j) {
          const uint32_t w = poly[j];
          if (w == p || w == c || w == q) continue;
          empty = !(orient2d(P(p), P(c), P(w)) >= 0 && orient2d(P(c), P(q), P(w)) >= 0 &&
                    orient2d(P(q), P(p), P(w)) >= 0);
        }
        if (!empty) continue;
        const double dx = P(q).x - P(p).x, dy = P(q).y - P(p).y, len = dx * dx + dy * dy;
        if (len < bestLen) bestLen = len, best = i;
      }
      if (best == n) return false;
      made->push_back({{poly[(best + n - 1) % n], poly[best], poly[(best + 1) % n]}});
      poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(best));
    }
    if (!(orient2d(P(poly[0]), P(poly[1]), P(poly[2])) > 0)) return false;
    made->push_back({{poly[0], poly[1], poly[2]}});
    return true;
  }

  // Drops the removed triangles and the vertices nothing uses any more.
  void compact() {
    std::vector<Tri> tris;
    for (uint32_t t = 0; t < mesh_.triangles.size(); ++t)
      if (alive_[t]) tris.push_back(mesh_.triangles[t]);
    mesh_ = keepUsedVertices(mesh_, std::move(tris));
  }

  TileMesh& mesh_;
  std::vector<uint32_t> out_, in_;  // boundary successor / predecessor, kNone if not on the boundary
  std::vector<uint8_t> manifold_;   // at most one boundary edge out and in
  std::vector<std::vector<uint32_t>> tris_;
  std::vector<uint8_t> alive_;
  BorderLineStats stats_;
};

}  // namespace

std::vector<std::size_t> profileKeep(const std::vector<double>& along, const std::vector<double>& z, double tolerance) {
  const std::size_t n = along.size();
  if (n == 0) return {};
  std::vector<uint8_t> keep(n, 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, n - 1}};
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    if (j <= i + 1) continue;
    std::size_t worst = i;
    double worstDev = tolerance;
    for (std::size_t k = i + 1; k < j; ++k) {
      const double t = (along[k] - along[i]) / (along[j] - along[i]);
      const double dev = std::fabs(z[k] - (z[i] + t * (z[j] - z[i])));
      if (dev > worstDev) worstDev = dev, worst = k;
    }
    if (worst == i) continue;
    keep[worst] = 1;
    todo.push_back({i, worst});
    todo.push_back({worst, j});
  }
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < n; ++k)
    if (keep[k]) out.push_back(k);
  return out;
}

BorderLineStats simplifyBorderLines(TileMesh& mesh, const std::vector<SeamLine>& lines, double tolerance,
                                    double holeTolerance) {
  BorderSimplifier s(mesh);
  s.run(lines, tolerance, holeTolerance);
  return s.stats();
}

}  // namespace landmesh
