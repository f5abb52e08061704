#include "landmesh/grid/grid_mesh.hpp"

#include <cmath>
#include <cstdint>

namespace landmesh {

TileMesh buildGridMesh(const HeightGrid& g) {
  TileMesh mesh;
  mesh.positions.reserve(g.z.size());
  if (g.hasColors()) mesh.colors.reserve(g.z.size());
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const std::size_t k = g.index(i, j);
      if (std::isnan(g.z[k])) continue;
      mesh.positions.push_back({g.xs[i], g.ys[j], static_cast<double>(g.z[k])});
      if (g.hasColors()) mesh.colors.push_back(g.colors[k]);
    }
  }
  if (g.width >= 2 && g.height >= 2) {
    mesh.triangles.reserve(static_cast<std::size_t>(g.width - 1) * static_cast<std::size_t>(g.height - 1) * 2);
  }
  forEachGridTriangle(g, [&](const Tri& t, const std::array<uint32_t, 3>&) { mesh.triangles.push_back(t); });
  return mesh;
}

}  // namespace landmesh
