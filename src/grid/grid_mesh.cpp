#include "landmesh/grid/grid_mesh.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace landmesh {

TileMesh buildGridMesh(const HeightGrid& g) {
  TileMesh mesh;
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> vertexOf(g.z.size(), kNone);
  mesh.positions.reserve(g.z.size());
  if (g.hasColors()) mesh.colors.reserve(g.z.size());
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const std::size_t k = g.index(i, j);
      if (std::isnan(g.z[k])) continue;
      vertexOf[k] = static_cast<uint32_t>(mesh.positions.size());
      mesh.positions.push_back({g.xs[i], g.ys[j], static_cast<double>(g.z[k])});
      if (g.hasColors()) mesh.colors.push_back(g.colors[k]);
    }
  }
  if (g.width >= 2 && g.height >= 2) {
    mesh.triangles.reserve(static_cast<std::size_t>(g.width - 1) * static_cast<std::size_t>(g.height - 1) * 2);
  }
  for (int j = 0; j + 1 < g.height; ++j) {
    for (int i = 0; i + 1 < g.width; ++i) {
      // a = NW, b = NE, c = SW, d = SE (row j is north of row j + 1).
      const uint32_t a = vertexOf[g.index(i, j)], b = vertexOf[g.index(i + 1, j)];
      const uint32_t c = vertexOf[g.index(i, j + 1)], d = vertexOf[g.index(i + 1, j + 1)];
      const int valid = (a != kNone) + (b != kNone) + (c != kNone) + (d != kNone);
      if (valid < 3) continue;
      if (valid == 3) {
        if (a == kNone) mesh.triangles.push_back({{b, c, d}});
        else if (b == kNone) mesh.triangles.push_back({{a, c, d}});
        else if (c == kNone) mesh.triangles.push_back({{a, d, b}});
        else mesh.triangles.push_back({{a, c, b}});
        continue;
      }
      const double zad = std::fabs(mesh.positions[a].z - mesh.positions[d].z);
      const double zbc = std::fabs(mesh.positions[b].z - mesh.positions[c].z);
      if (zad <= zbc) {  // horizontal extents of both diagonals are equal
        mesh.triangles.push_back({{a, c, d}});
        mesh.triangles.push_back({{a, d, b}});
      } else {
        mesh.triangles.push_back({{a, c, b}});
        mesh.triangles.push_back({{b, c, d}});
      }
    }
  }
  return mesh;
}

}  // namespace landmesh
