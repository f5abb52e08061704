// Small nodata holes filled before meshing (`landmesh run --fill-holes PX`).
//
// A hole is a 4-connected set of invalid (NaN) pixels. It is *small* when
// its bounding box is at most maxAcross x maxAcross pixels; small holes are
// filled, larger ones stay open (water, a missing flight strip). A small
// hole is filled with the harmonic (Laplace) interpolation of its rim: every
// filled pixel is the mean of its 4-neighbours inside the raster, solved
// exactly (conjugate gradient, in double precision) over the whole hole with
// the valid pixels around it as the boundary. So a one-pixel hole gets the
// mean of its four neighbours, filled heights stay within the rim's range
// (no overshoot), and a hole across a roof edge becomes a smooth ramp
// rather than the bull's eyes of inverse-distance weighting.
//
// Why whole holes and the rim only: the fill of a hole depends on nothing
// but the hole's pixels and its rim's heights, so it can be decided and
// computed exactly in any window that contains hole and rim. That is what
// makes a tiled run's filled heights independent of the tile size, the
// overlap and the thread count (see the window contract of fillSmallHoles).
//
// Units: pixels of the grid given (the pipeline calls it on sampled pixels).
#pragma once

#include <cstdint>

namespace landmesh {

// Which sides of the array are cut by a window (the raster continues beyond
// them) rather than the raster's own edge.
struct OpenSides {
  bool west = false, east = false, north = false, south = false;
};

// Fills, in place, every small hole of the width x height row-major array z
// (row 0 north; NaN = invalid) that touches no open side and has at least
// one valid pixel on its rim. Holes touching an open side are left as they
// are: their extent is not known from the array. Returns the number of
// pixels filled; when `filled` is not null, sets filled[k] = 1 for every
// pixel filled and leaves the other entries unchanged (width * height bytes).
// maxAcross < 1 fills nothing.
//
// Window contract: let the array be a window of a raster whose open sides
// are the window's cut sides. For every pixel at least maxAcross pixels away
// from each open side, the result (filled or not, and its value, bit for
// bit) is the same as for the whole raster: a small hole holding that pixel
// lies within maxAcross - 1 pixels of it, its rim within maxAcross, so both
// are inside the window and the hole touches no open side; a hole holding it
// that touches an open side reaches at least maxAcross pixels away and so is
// not small. Callers read a margin of maxAcross pixels beyond what they keep.
//
// Deterministic: the solve visits the hole's pixels in raster order, so the
// result does not depend on where the window starts. Allocates its work
// buffers (may throw std::bad_alloc); otherwise never fails.
int64_t fillSmallHoles(float* z, int width, int height, int maxAcross, OpenSides open, uint8_t* filled = nullptr);

}  // namespace landmesh
