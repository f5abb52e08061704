// Plain mesh value types shared by every step of the method.
//
// Units and frame (the "raster frame"): x metres east of the DSM's west
// edge, y metres north of the DSM's south edge, z height in the DSM's units
// (metres). This is exactly the OBJ contract frame of docs/contracts.md, so a vertex
// needs no conversion on output; the double origin [x0, y0, 0] lives in the
// run's report. Positions are double so that tile-local arithmetic far from
// the origin keeps sub-millimetre precision and seam vertices computed from
// the same integers are bit-identical in both neighbours.
#pragma once

#include <algorithm>

#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <utility>
#include <vector>

namespace landmesh {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

// Hash of a position for exact look-ups (unordered containers of Vec3):
// consistent with ==, so -0 and +0 hash alike.
struct PositionHash {
  std::size_t operator()(const Vec3& p) const {
    uint64_t h = 1469598103934665603ull;
    for (double d : {p.x, p.y, p.z}) {
      if (d == 0) d = 0;
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
      h ^= h >> 29;
    }
    return static_cast<std::size_t>(h);
  }
};

// Linear RGB in [0, 1]; used by simplification as the colour attribute.
struct Rgb {
  float r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// A triangle as three vertex indices, counter-clockwise seen from above
// (from +z looking down), i.e. positive signed area in the x-y plane.
struct Tri {
  uint32_t v[3] = {0, 0, 0};
  friend bool operator==(const Tri&, const Tri&) = default;
};

// An indexed triangle mesh in the raster frame. `colors` is either empty
// (untextured run) or has one entry per position.
struct TileMesh {
  std::vector<Vec3> positions;
  std::vector<Rgb> colors;
  std::vector<Tri> triangles;

  bool hasColors() const { return !colors.empty(); }
  friend bool operator==(const TileMesh&, const TileMesh&) = default;
};

// Axis-aligned rectangle in the raster frame (metres). Used for core
// boundaries (cut lines) and window borders (the lines border vertices
// must stay on during simplification).
struct Rect {
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
  friend bool operator==(const Rect&, const Rect&) = default;
};

// The mesh made of `triangles` (indices into a mesh of vertexCount
// vertices) and the vertices they use, in their original order;
// append(v, out) appends vertex v's position (and colour) to `out`. kept
// (when non-null) gets each new vertex's original index.
template <class Append>
TileMesh keepUsedVerticesOf(std::size_t vertexCount, std::vector<Tri> triangles, Append&& append,
                            std::vector<uint32_t>* kept = nullptr) {
  constexpr uint32_t kUnused = 0xffffffffu;
  std::vector<uint32_t> index(vertexCount, kUnused);
  for (const Tri& t : triangles)
    for (uint32_t v : t.v) index[v] = 0;
  TileMesh out;
  if (kept) kept->clear();
  for (uint32_t v = 0; v < vertexCount; ++v) {
    if (index[v] == kUnused) continue;
    if (kept) kept->push_back(v);
    index[v] = static_cast<uint32_t>(out.positions.size());
    append(v, out);
  }
  for (Tri& t : triangles)
    for (uint32_t& v : t.v) v = index[v];
  out.triangles = std::move(triangles);
  return out;
}

// The same with the vertices (and colours) of `mesh`.
inline TileMesh keepUsedVertices(const TileMesh& mesh, std::vector<Tri> triangles,
                                 std::vector<uint32_t>* kept = nullptr) {
  return keepUsedVerticesOf(
      mesh.positions.size(), std::move(triangles),
      [&](uint32_t v, TileMesh& out) {
        out.positions.push_back(mesh.positions[v]);
        if (mesh.hasColors()) out.colors.push_back(mesh.colors[v]);
      },
      kept);
}

// Twice the signed area of triangle (a, b, c) projected on the x-y plane;
// positive when counter-clockwise seen from above.
inline double orient2d(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// True when the triangle is counter-clockwise seen from above and each of
// its heights (the distance of a vertex from the line through the other
// two) is at least minHeight metres: a triangle that stays valid when its
// coordinates are perturbed by much less than minHeight (text output).
inline bool hasMinHeight(const Vec3& a, const Vec3& b, const Vec3& c, double minHeight) {
  const double a2 = orient2d(a, b, c);
  if (!(a2 > 0)) return false;
  auto len2 = [](const Vec3& p, const Vec3& q) { return (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y); };
  const double longest = std::max({len2(a, b), len2(b, c), len2(c, a)});
  return a2 * a2 >= minHeight * minHeight * longest;
}

}  // namespace landmesh
