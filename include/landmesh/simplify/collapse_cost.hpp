// The priority of a collapse in step 3: the quadric error of Garland &
// Heckbert 1997 plus, with colour, the appearance term of Garland &
// Heckbert 1998 / Hoppe 1999. As in Hoppe 99 the colour of a merged vertex
// is not a free unknown of the position solve: it is the area-weighted mean
// of the merged colours, and the colour error is the area-weighted sum of
// squared colour deviations from that mean (kept as moments w, sum w c,
// sum w |c|^2 per vertex).
//
// Only the order of the collapses depends on it: the vertical bound is the
// exact check's (vertical_check.hpp), never the quadric's.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/simplify/quadric.hpp"
#include "landmesh/simplify/tile_topology.hpp"

namespace landmesh {

class CollapseCost {
 public:
  // Per-vertex quadrics from the planes of mesh's triangles (a third of each
  // triangle's area to each corner); with useColor (mesh has colours), each
  // vertex's colour weighted by the thirds of all its triangles.
  // colorWeight: metres per unit of RGB distance (SimplifyOptions).
  // Coordinates are taken relative to `origin` (metres, raster frame).
  CollapseCost(const TileMesh& mesh, const Vec3& origin, bool useColor, double colorWeight);

  // The parts of an edge's cost that do not depend on the placement.
  struct Edge {
    Quadric q;         // the two vertices' quadrics
    double color = 0;  // colorWeight^2 * the merged colour error (0 without colour)
  };
  Edge edge(uint32_t a, uint32_t b) const;
  double at(const Edge& e, const Vec3& pos) const;
  double of(const CollapsePlan& p) const { return at(edge(p.removed, p.kept), p.pos); }
  // The quadric's minimiser (raster frame), when the system is regular.
  bool optimum(const Edge& e, Vec3* pos) const;
  // After the collapse of `removed` onto `kept`.
  void merge(uint32_t kept, uint32_t removed);
  // The area-weighted mean colour of what merged into v, when colour is on
  // and v has weight; else `fallback`.
  Rgb color(uint32_t v, const Rgb& fallback) const;

 private:
  struct ColorMoments {
    double w = 0, s0 = 0, s1 = 0, s2 = 0, ss = 0;
  };
  Vec3 local(const Vec3& p) const { return {p.x - origin_.x, p.y - origin_.y, p.z - origin_.z}; }

  Vec3 origin_;
  bool useColor_;
  double colorWeight2_;
  std::vector<Quadric> quadric_;
  std::vector<ColorMoments> color_;
};

}  // namespace landmesh
