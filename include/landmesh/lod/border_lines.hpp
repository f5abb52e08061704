// Levels of detail: simplifying a parent tile's border lines so that two
// parents that share a side keep sharing it exactly.
//
// A 3D Tiles parent is the merge of its 2 x 2 children. Its four sides are
// the children's outer seams, point for point the same as the neighbouring
// parent's (the leaves are stitched). The interior is simplified freely
// (the border locked, simplify_tile.hpp); the border itself is simplified
// here, by a decision that depends only on the points of the line: the
// Douglas-Peucker simplification of each chain of boundary points along the
// line, in its (position along the line, height) profile. The neighbour
// sees the same points, so it removes the same ones, and both sides stay
// identical: no crack between parents of one level.
//
// A removed border point's star (its half-disc of triangles) is
// triangulated again without it (ear clipping, counter-clockwise, no
// zero-area triangle), which is always possible for a border point of a
// valid height-field mesh.
//
// Frame: the raster frame (metres). Kernel: no exceptions, no I/O.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/stitch/stitch_seam.hpp"

namespace landmesh {

struct BorderLineStats {
  int64_t chains = 0;       // chains of boundary points along the lines
  int64_t removed = 0;      // border points removed
  int64_t unremovable = 0;  // points the profile dropped but whose star could not be triangulated again (kept)
  int64_t removedFromHoles = 0;  // hole-outline points removed
};

// The indices (into `points`, in the given order) that the Douglas-Peucker
// simplification of the profile keeps: the first and the last always, and
// recursively the point of largest |z - chord| when it exceeds `tolerance`
// metres (ties: the one nearest the start). `along` must be strictly
// increasing. The result only depends on the values, so a line read in
// either direction (reversed back) gives the same points.
std::vector<std::size_t> profileKeep(const std::vector<double>& along, const std::vector<double>& z, double tolerance);

// Removes, on every line of `lines`, the boundary points of `mesh` that
// profileKeep drops from their chain. A chain is a maximal run of boundary
// edges lying on the line; its end points (corners, where a hole or the
// line's end interrupts the border) always stay. Triangles stay
// counter-clockwise with positive area seen from above; unused vertices are
// dropped (the others keep their order).
//
// With holeTolerance > 0 (metres), the outlines of nodata holes (boundary
// points on none of the lines) are simplified too: a point goes when the
// outline edge that replaces it stays within holeTolerance seen from above
// and `tolerance` vertically of every point it stands for, and the
// triangle it cuts off or adds holds no other vertex (so nothing overlaps:
// holes may grow or shrink by up to holeTolerance, never fold). These points
// are no neighbour's business: a hole outline meets a line only at a chain
// end, which stays.
BorderLineStats simplifyBorderLines(TileMesh& mesh, const std::vector<SeamLine>& lines, double tolerance,
                                    double holeTolerance = 0);

}  // namespace landmesh
