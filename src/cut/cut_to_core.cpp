#include "landmesh/cut/cut_to_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

namespace landmesh {
namespace {

// A half-plane: keep points with sign * (coord - value) >= 0, where coord is
// x (axis 0) or y (axis 1).
struct HalfPlane {
  int axis;
  double value;
  double sign;
  double distance(const Vec3& p) const { return sign * ((axis == 0 ? p.x : p.y) - value); }
};

bool lexLess(const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); }

class Clipper {
 public:
  Clipper(TileMesh& mesh, const HalfPlane& plane) : mesh_(mesh), plane_(plane) {}

  // Index of the point where edge (inside, outside) meets the line.
  uint32_t intersect(uint32_t in, double dIn, uint32_t out) {
    if (dIn == 0.0) return in;
    const uint64_t key = in < out ? (uint64_t{in} << 32 | out) : (uint64_t{out} << 32 | in);
    auto [it, inserted] = cache_.try_emplace(key, 0u);
    if (!inserted) return it->second;
    // Canonical order: interpolate from the lexicographically smaller end.
    uint32_t a = in, b = out;
    if (lexLess(mesh_.positions[b], mesh_.positions[a])) std::swap(a, b);
    const Vec3 pa = mesh_.positions[a], pb = mesh_.positions[b];
    const double da = plane_.distance(pa), db = plane_.distance(pb);
    const double t = da / (da - db);
    Vec3 p{pa.x + t * (pb.x - pa.x), pa.y + t * (pb.y - pa.y), pa.z + t * (pb.z - pa.z)};
    (plane_.axis == 0 ? p.x : p.y) = plane_.value;
    it->second = static_cast<uint32_t>(mesh_.positions.size());
    mesh_.positions.push_back(p);
    if (mesh_.hasColors()) {
      const Rgb ca = mesh_.colors[a], cb = mesh_.colors[b];
      const float tf = static_cast<float>(t);
      mesh_.colors.push_back({ca.r + tf * (cb.r - ca.r), ca.g + tf * (cb.g - ca.g), ca.b + tf * (cb.b - ca.b)});
    }
    return it->second;
  }

  void emit(std::vector<Tri>& out, uint32_t a, uint32_t b, uint32_t c) const {
    if (a == b || b == c || a == c) return;
    if (orient2d(mesh_.positions[a], mesh_.positions[b], mesh_.positions[c]) <= 0.0) return;
    out.push_back({{a, b, c}});
  }

  // Vertices closer to the line than kSnap metres are put on it, so that no
  // clipped triangle is thinner than the precision the writers keep.
  static constexpr double kSnap = 1e-6;
  void snapNearLine() {
    for (Vec3& p : mesh_.positions) {
      const double d = plane_.distance(p);
      if (d != 0.0 && std::fabs(d) < kSnap) (plane_.axis == 0 ? p.x : p.y) = plane_.value;
    }
  }

  void run() {
    snapNearLine();
    std::vector<Tri> out;
    out.reserve(mesh_.triangles.size());
    for (const Tri& t : mesh_.triangles) {
      double d[3];
      int inside = 0;
      for (int k = 0; k < 3; ++k) {
        d[k] = plane_.distance(mesh_.positions[t.v[k]]);
        inside += d[k] >= 0.0;
      }
      if (inside == 3) {
        out.push_back(t);
        continue;
      }
      if (inside == 0) continue;
      // Rotate so that the lone vertex (inside for case 1, outside for case 2) is first.
      int lone = 0;
      for (int k = 0; k < 3; ++k) {
        if ((d[k] >= 0.0) == (inside == 1)) lone = k;
      }
      const uint32_t a = t.v[lone], b = t.v[(lone + 1) % 3], c = t.v[(lone + 2) % 3];
      const double da = d[lone], db = d[(lone + 1) % 3], dc = d[(lone + 2) % 3];
      if (inside == 1) {  // a inside: triangle (a, ab', ac')
        emit(out, a, intersect(a, da, b), intersect(a, da, c));
      } else {  // a outside, b and c inside: quadrilateral (b, c, ca', ab')
        const uint32_t ab = intersect(b, db, a), ca = intersect(c, dc, a);
        emit(out, b, c, ca);
        emit(out, b, ca, ab);
      }
    }
    mesh_.triangles = std::move(out);
  }

 private:
  TileMesh& mesh_;
  HalfPlane plane_;
  std::unordered_map<uint64_t, uint32_t> cache_;
};

void removeUnusedVertices(TileMesh& mesh) {
  constexpr uint32_t kUnused = UINT32_MAX;
  std::vector<uint32_t> remap(mesh.positions.size(), kUnused);
  for (const Tri& t : mesh.triangles)
    for (uint32_t v : t.v) remap[v] = 0;
  uint32_t next = 0;
  for (std::size_t i = 0; i < remap.size(); ++i) {
    if (remap[i] == kUnused) continue;
    remap[i] = next;
    mesh.positions[next] = mesh.positions[i];
    if (mesh.hasColors()) mesh.colors[next] = mesh.colors[i];
    ++next;
  }
  mesh.positions.resize(next);
  if (mesh.hasColors()) mesh.colors.resize(next);
  for (Tri& t : mesh.triangles)
    for (uint32_t& v : t.v) v = remap[v];
}

// Metres: two seam points closer than `snap` along a line are one only when
// their heights agree to this (a wall crossing the line keeps both).
constexpr double kSameSeamHeight = 1e-3;

// Merges seam points on one cut line (axis 0: x == value, 1: y == value)
// that lie within `snap` of each other along it, at heights within
// kSameSeamHeight, and are joined by a boundary edge on the line: one is
// removed onto the other (a half-edge collapse of that edge). A run end (a
// point with a boundary edge off the line: a core corner, the window's
// outer border, a nodata gap) is never the one removed; otherwise the later
// point along the line goes. Skipped where the collapse would break the
// link condition (two triangles on one edge) or turn a remaining triangle
// clockwise or flat. The kept point keeps its position and height: the
// seam's profile moves by at most kSameSeamHeight, its footprint by at most
// `snap`.
void mergeNearSeamPoints(TileMesh& mesh, int axis, double value, double snap) {
  auto on = [&](const Vec3& p) { return (axis == 0 ? p.x : p.y) == value; };
  auto along = [&](const Vec3& p) { return axis == 0 ? p.y : p.x; };
  std::unordered_map<uint32_t, std::vector<uint32_t>> trisOf;  // triangles of the points on the line
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t].v)
      if (on(mesh.positions[v])) trisOf[v].push_back(t);
  if (trisOf.size() < 2) return;
  std::vector<uint32_t> points;
  for (const auto& [v, ts] : trisOf) points.push_back(v);
  std::sort(points.begin(), points.end(), [&](uint32_t a, uint32_t b) {
    return std::make_pair(along(mesh.positions[a]), a) < std::make_pair(along(mesh.positions[b]), b);
  });
  std::vector<char> dead(mesh.triangles.size(), 0);
  auto tryRemove = [&](uint32_t r, uint32_t k) {
    std::vector<uint32_t>& rt = trisOf[r];
    std::vector<uint32_t>& kt = trisOf[k];
    auto has = [&](uint32_t t, uint32_t v) {
      const Tri& tr = mesh.triangles[t];
      return tr.v[0] == v || tr.v[1] == v || tr.v[2] == v;
    };
    // Link condition: the vertices r and k share are exactly the apices of
    // the triangles on edge (r, k).
    std::vector<uint32_t> apices, nr, nk;
    for (uint32_t t : rt) {
      if (dead[t]) continue;
      for (uint32_t v : mesh.triangles[t].v) {
        if (v == r) continue;
        if (has(t, k)) { if (v != k) apices.push_back(v); }
        else nr.push_back(v);
      }
    }
    if (apices.empty()) return false;  // not joined by an edge: different runs
    for (uint32_t t : kt)
      if (!dead[t])
        for (uint32_t v : mesh.triangles[t].v) nk.push_back(v);
    for (uint32_t v : nr)
      if (std::find(nk.begin(), nk.end(), v) != nk.end() && std::find(apices.begin(), apices.end(), v) == apices.end())
        return false;
    for (uint32_t t : rt) {
      if (dead[t] || has(t, k)) continue;
      Vec3 q[3];
      for (int i = 0; i < 3; ++i) q[i] = mesh.positions[mesh.triangles[t].v[i] == r ? k : mesh.triangles[t].v[i]];
      if (!(orient2d(q[0], q[1], q[2]) > 0)) return false;
    }
    for (uint32_t t : rt) {
      if (dead[t]) continue;
      if (has(t, k)) { dead[t] = 1; continue; }
      for (uint32_t& v : mesh.triangles[t].v)
        if (v == r) v = k;
      kt.push_back(t);
    }
    rt.clear();
    return true;
  };
  // A boundary edge of v (on one live triangle only) that leaves the line.
  auto isRunEnd = [&](uint32_t v) {
    std::vector<std::pair<uint32_t, int>> edges;  // (other end, triangles on it)
    for (uint32_t t : trisOf[v]) {
      if (dead[t]) continue;
      const Tri& tr = mesh.triangles[t];
      for (int i = 0; i < 3; ++i) {
        if (tr.v[i] != v) continue;
        for (uint32_t w : {tr.v[(i + 1) % 3], tr.v[(i + 2) % 3]}) {
          auto it = std::find_if(edges.begin(), edges.end(), [&](const auto& e) { return e.first == w; });
          if (it == edges.end()) edges.push_back({w, 1});
          else ++it->second;
        }
      }
    }
    for (const auto& [w, count] : edges)
      if (count == 1 && !on(mesh.positions[w])) return true;
    return false;
  };
  uint32_t prev = points[0];
  for (std::size_t i = 1; i < points.size(); ++i) {
    const uint32_t cur = points[i];
    const Vec3 &pp = mesh.positions[prev], &pc = mesh.positions[cur];
    if (along(pc) - along(pp) <= snap && std::fabs(pc.z - pp.z) <= kSameSeamHeight) {
      if (!isRunEnd(cur)) {
        if (tryRemove(cur, prev)) continue;
      } else if (!isRunEnd(prev) && tryRemove(prev, cur)) {
        prev = cur;
        continue;
      }
    }
    prev = cur;
  }
  std::size_t out = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    if (!dead[t]) mesh.triangles[out++] = mesh.triangles[t];
  mesh.triangles.resize(out);
}

}  // namespace

// Moves vertices within `snap` of an active line onto it, except where a
// triangle around them would lose its counter-clockwise orientation (those
// vertices stay where they are).
void snapToLines(TileMesh& mesh, const double lines[4], const bool active[4], double snap) {
  const std::size_t n = mesh.positions.size();
  std::vector<Vec3> moved = mesh.positions;
  std::vector<char> snapped(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    Vec3& p = moved[v];
    for (int k = 0; k < 4; ++k) {
      if (!active[k]) continue;
      double& c = k < 2 ? p.x : p.y;
      if (c != lines[k] && std::abs(c - lines[k]) < snap) {
        c = lines[k];
        snapped[v] = 1;
      }
    }
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (const Tri& t : mesh.triangles) {
      if (!snapped[t.v[0]] && !snapped[t.v[1]] && !snapped[t.v[2]]) continue;
      if (orient2d(moved[t.v[0]], moved[t.v[1]], moved[t.v[2]]) > 0) continue;
      for (uint32_t v : t.v)
        if (snapped[v]) {
          moved[v] = mesh.positions[v];
          snapped[v] = 0;
          changed = true;
        }
    }
  }
  mesh.positions = std::move(moved);
}

TileMesh cutToCore(const TileMesh& input, const Rect& core, CutSides sides, double snap) {
  TileMesh mesh = input;
  const HalfPlane planes[4] = {{0, core.xmin, 1.0}, {0, core.xmax, -1.0}, {1, core.ymax, -1.0}, {1, core.ymin, 1.0}};
  const bool active[4] = {sides.west, sides.east, sides.north, sides.south};
  if (snap > 0) {
    const double lines[4] = {core.xmin, core.xmax, core.ymax, core.ymin};
    snapToLines(mesh, lines, active, snap);
  }
  for (int k = 0; k < 4; ++k) {
    if (active[k]) Clipper(mesh, planes[k]).run();
  }
  if (snap > 0) {
    const double lines[4] = {core.xmin, core.xmax, core.ymax, core.ymin};
    for (int k = 0; k < 4; ++k)
      if (active[k]) mergeNearSeamPoints(mesh, k < 2 ? 0 : 1, lines[k], snap);
  }
  removeUnusedVertices(mesh);
  return mesh;
}

}  // namespace landmesh
