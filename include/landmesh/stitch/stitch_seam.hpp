// Step 5 of the method: mesh merge ("stitching", Liu et al. section III.E,
// Figure 5) of two cut neighbour tiles along their common cut line.
//
// After the cut, both tiles end exactly on the line (bitwise the same
// coordinate across it) but at their own points and heights. Stitching makes
// them share the same boundary vertices bit for bit, in three pure steps so
// that the result never depends on which tile finished first:
//   1. extractSeamSide(): each tile's boundary vertices on the line, sorted
//      along it, with how far each may slide without flipping a triangle;
//   2. mergeSeam(): the final vertex list of the seam, a pure function of
//      the two sides (the west or north tile is the reference; the other
//      side's points are stitched to a reference point when it is an end
//      point or closer than epsilon and reachable, else to the reference
//      edge at their projection; then the reference's unstitched points);
//   3. applySeam(): each tile makes its boundary on the line exactly that
//      list (moving its own vertices, splitting boundary edges).
// Seam end points (core corners, ends on the raster hull) are pinned before
// extraction to a height computed from the sampled grid only
// (pinSeamEnds), so the four tiles around a corner agree whatever order
// their seams are stitched in.
//
// Frame: the raster frame (metres), see core/mesh.hpp.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"

namespace landmesh {

// A cut line: x == value (vertical, runs south-north) or y == value
// (horizontal, runs west-east).
struct SeamLine {
  bool vertical = true;
  double value = 0;
  // Coordinate along the line: y for vertical lines, x for horizontal ones.
  double along(const Vec3& p) const { return vertical ? p.y : p.x; }
  bool contains(const Vec3& p) const { return (vertical ? p.x : p.y) == value; }
};

struct SeamPoint {
  Vec3 position;
  // Interval (along the line, metres) the vertex may slide within without
  // flipping or degenerating any adjacent triangle (seen from above).
  double slideMin = 0, slideMax = 0;
  // True when a boundary edge of the mesh joins this point to the next one.
  bool connectedToNext = false;
};

// The boundary vertices of `mesh` lying exactly on `line`, sorted by their
// coordinate along it. Only vertices on boundary edges that lie on the line
// are taken (an isolated touching vertex is taken too).
std::vector<SeamPoint> extractSeamSide(const TileMesh& mesh, const SeamLine& line);

struct StitchOptions {
  double epsilon = 0.05;  // metres: snap distance for stitch-to-point
};

// The seam's final ordered points (positions only), shared by both tiles.
std::vector<Vec3> mergeSeam(const std::vector<SeamPoint>& reference, const std::vector<SeamPoint>& moved,
                            const StitchOptions& options);

// Makes the boundary of `mesh` on `line` consist exactly of the points of
// `merged` that fall within the mesh's own extent on that line: vertices are
// moved onto their stitched point, boundary edges are split at missing
// points (fan from the opposite vertex). Never flips a triangle seen from
// above. Points in gaps of the mesh (nodata) are ignored.
void applySeam(TileMesh& mesh, const SeamLine& line, const std::vector<Vec3>& merged);

// Sets the height of every vertex of `mesh` that is an end point of a seam
// (a corner of `core` on a side that is cut, or where a cut line meets the
// window's outer border) to the sampled grid's bilinear height there.
struct CutSides;
void pinSeamEnds(TileMesh& mesh, const HeightGrid& grid, const Rect& core, const CutSides& sides);

}  // namespace landmesh
