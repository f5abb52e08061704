#include "landmesh/geo/globe_tile.hpp"

#include <algorithm>
#include <vector>

namespace landmesh {

Status placeOnGlobe(const TileMesh& mesh, const Rect& core, double x0, double y0, const Georeference& geo,
                    GlobeTile* out) {
  const std::size_t n = mesh.positions.size();
  double zmin = 0, zmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    zmin = i == 0 ? mesh.positions[i].z : std::min(zmin, mesh.positions[i].z);
    zmax = i == 0 ? mesh.positions[i].z : std::max(zmax, mesh.positions[i].z);
  }
  // The frame's origin first, then every vertex, in one call.
  std::vector<Vec3> enh(n + 1), ecef(n + 1);
  enh[0] = {x0 + (core.xmin + core.xmax) / 2, y0 + (core.ymin + core.ymax) / 2, (zmin + zmax) / 2};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = mesh.positions[i];
    enh[i + 1] = {x0 + p.x, y0 + p.y, p.z};
  }
  LANDMESH_RETURN_IF_ERROR(projectToEcef(geo, enh.data(), n + 1, ecef.data()));
  GlobeTile g;
  g.frame = eastNorthUpAt(ecef[0]);
  g.mesh.triangles = mesh.triangles;
  g.mesh.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 l = toLocal(g.frame, ecef[i + 1]);
    g.mesh.positions[i] = l;
    if (i == 0) {
      g.lo = g.hi = l;
    } else {
      g.lo = {std::min(g.lo.x, l.x), std::min(g.lo.y, l.y), std::min(g.lo.z, l.z)};
      g.hi = {std::max(g.hi.x, l.x), std::max(g.hi.y, l.y), std::max(g.hi.z, l.z)};
    }
  }
  *out = std::move(g);
  return Status::ok();
}

}  // namespace landmesh
