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
#include "landmesh/cut/cut_to_core.hpp"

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
  // Interval (absolute coordinates along the line, metres) the vertex may
  // slide within without flipping or degenerating any adjacent triangle seen
  // from above: slideMin <= along(position) <= slideMax. It keeps every
  // adjacent triangle at >= kSlideMinAreaRatio of its area (seen from above)
  // and stays strictly between the neighbouring points on the line. It is
  // empty (slideMin == slideMax == along(position)) for points that must not
  // slide: run ends (seam ends, points next to nodata, isolated points).
  // Points sharing a triangle with a boundary vertex off the line (which
  // another seam may move or split, see applySeam()) slide by at most
  // kNearBoundaryNudge, enough to merge near-duplicate seam points.
  double slideMin = 0, slideMax = 0;
  // True when a boundary edge of the mesh joins this point to the next one.
  // Maximal connected sequences are "runs"; gaps between runs are nodata.
  bool connectedToNext = false;
};

// Smallest fraction of its area (seen from above) a triangle keeps when one
// of its seam vertices slides within [slideMin, slideMax].
inline constexpr double kSlideMinAreaRatio = 0.1;
// Metres: the largest slide of a point next to another boundary.
inline constexpr double kNearBoundaryNudge = 1e-3;
// Relative to max(1 m, |coordinate|): two seam points closer than this along
// the line are the same point (the rounding of two cuts of one edge).
inline constexpr double kSameAlongTolerance = 1e-12;

// The boundary vertices of `mesh` lying exactly on `line`, sorted by their
// coordinate along it (ties by vertex index). Only vertices on boundary
// edges that lie on the line are taken (an isolated touching vertex is taken
// too). Pure: depends on the mesh's values only.
std::vector<SeamPoint> extractSeamSide(const TileMesh& mesh, const SeamLine& line);

struct StitchOptions {
  // Metres along the line: a moved point closer than this to a reference
  // point is stitched to it (stitch-to-point), else split into the reference
  // edge (stitch-to-edge). Seam/run ends of the reference attract the
  // nearest moved point at any distance (Figure 5's "corner" case). Either
  // happens only within the moved point's slide interval.
  double epsilon = 0.05;
};

// The seam's final ordered points (positions only, sorted along the line),
// shared by both tiles: a pure function of the two sides (same inputs, same
// bytes). `reference` is the west (vertical line) or north (horizontal line)
// tile's side, `moved` the other one's, both from extractSeamSide() on the
// same line. Rules, within each overlap of a reference run and a moved run
// (points of one side in a gap of the other are kept as they are):
//   - every reference point is kept bit for bit;
//   - run end points of the moved side never move along the line;
//   - a moved point at the same coordinate as a reference point, or stitched
//     to its nearest reference point (closer than epsilon, or that point is
//     a run end; the target must be unclaimed, inside its slide interval and
//     keep the order of the moved points), becomes that reference point;
//   - any other moved point keeps its coordinate along the line and takes
//     the reference polyline's height there (linear on the reference edge,
//     from its lower end: computed once here, used by both tiles).
// So the seam's height profile is the reference side's, refined.
std::vector<Vec3> mergeSeam(const std::vector<SeamPoint>& reference, const std::vector<SeamPoint>& moved,
                            const StitchOptions& options);

// Makes the boundary of `mesh` on `line` consist exactly of the points of
// `merged` that fall within the mesh's own extent on that line: each own
// boundary vertex takes the merged point at its coordinate along the line,
// or, when there is none (it was stitched to a point), the nearest merged
// point (ties: the lower one), which mergeSeam() guarantees to be its
// target; then boundary edges on the line are split at the merged points
// strictly inside them (fan from the opposite vertex; colours interpolated
// along the edge). Points in gaps of the mesh (nodata) are ignored. Never
// flips a triangle seen from above when `mesh` is the one `merged` was
// extracted from, with at most other lines' seams applied since (call it
// for the tile's cut sides in the fixed order west, east, north, south).
// Only vertices exactly on the line change; existing vertices keep their
// index, new ones are appended.
void applySeam(TileMesh& mesh, const SeamLine& line, const std::vector<Vec3>& merged);

// Sets the height of every vertex of `mesh` that is an end point of a seam
// to a value computed from the sampled grid `grid` (the tile's window) only,
// so every tile around the point computes the same double:
//   - a corner of `core` where two cut sides meet: bilinear interpolation of
//     the surrounding pixel centres, weights renormalised over the valid
//     ones;
//   - where a cut line meets the window's outer border (the raster hull,
//     the outer row/column of pixel centres): linear interpolation along
//     that row/column between its two valid neighbours (or the one valid).
// `core` is the tile's core (metres, cut lines on pixel edges), `sides` the
// sides that were cut. Only z changes, so no triangle flips. A vertex must
// sit exactly on the end point to be pinned (cutToCore guarantees that).
void pinSeamEnds(TileMesh& mesh, const HeightGrid& grid, const Rect& core, const CutSides& sides);

}  // namespace landmesh
