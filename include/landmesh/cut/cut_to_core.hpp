// Step 4 of the method: mesh cut (Liu et al., section III.D).
//
// A simplified window mesh is cut exactly along each core boundary that has
// a neighbour: a straight line on a sampled pixel edge, in the middle of the
// overlap. Triangles crossing a line are re-triangulated: with one vertex
// inside, the two outside vertices are replaced by the intersection points;
// with two inside, the quadrilateral is split into two triangles.
//
// Frame: the raster frame (metres). Vertical lines (west/east) are cut
// first, then horizontal ones (north/south), so that the four tiles around a
// corner compute the corner point from the same segment. Intersection points
// are interpolated from the edge's endpoints taken in a canonical order
// (lexicographic by position) and their coordinate across the line is set to
// the line's exact value, so two neighbours that share an edge produce
// bit-identical seam vertices.
#pragma once

#include "landmesh/core/mesh.hpp"

namespace landmesh {

struct CutSides {
  bool west = false, east = false, north = false, south = false;
};

// Keeps the part of `mesh` with x >= core.xmin (if sides.west), x <= core.xmax
// (east), y <= core.ymax (north), y >= core.ymin (south). Vertices exactly on
// a line count as inside. Triangles that become degenerate (zero area seen
// from above) are dropped; unused vertices are removed; surviving vertices
// keep their relative order, new ones follow. Colours are interpolated when
// present. Orientation (counter-clockwise from above) is preserved.
// Before cutting, a vertex closer than `snap` metres to an active line
// (and not on it) is moved onto it, unless that would flip or flatten one
// of its triangles: a vertex micrometres beside a line would otherwise give
// a cluster of seam points micrometres apart, one per crossing edge
// (slivers; points that print as one). The pipeline passes 5e-5 pixel,
// half the simplifier's smallest triangle height (hasMinHeight), so no
// triangle can flip.
TileMesh cutToCore(const TileMesh& mesh, const Rect& core, CutSides sides, double snap = 0.0);

// The pipeline's snap, in sampled pixels (times the smaller side of a
// sampled pixel in metres).
inline constexpr double kCutSnapPixels = 5e-5;

}  // namespace landmesh
