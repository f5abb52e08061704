#include "landmesh/cut/cut_to_core.hpp"

#include <cmath>
#include <cstdint>
#include <tuple>
#include <unordered_map>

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
  removeUnusedVertices(mesh);
  return mesh;
}

}  // namespace landmesh
