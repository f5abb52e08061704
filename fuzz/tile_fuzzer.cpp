// libFuzzer target: the whole per-tile kernel chain on a small fuzzed raster.
//
// The input decodes (fuzz_case.hpp, byte by byte from the front, zeros once
// it runs out) into a raster layout and heights, then runs what the pipeline
// runs per tile, for every tile of the plan:
//   grid mesh -> simplify (maxError or ratio, or none) -> cut -> pinSeamEnds
//   -> extractSeamSide -> seam merge as the pipeline's SeamBoard does it
//   (tiles arrive in a fuzzed order, each seam merged with mergeSeam once
//   both tiles are there) -> applySeam west, east, north, south
//   -> refineToMaxError (maxError mode) -> the 3D Tiles parents of level 1
//   (lod_parent.hpp)
// and aborts (after one line on stderr) when an invariant breaks:
//   - no crash, no sanitizer report (built with ASan + UBSan);
//   - every triangle has valid indices, is counter-clockwise and
//     non-degenerate seen from above, has finite vertices, and no vertex on
//     or strictly inside it is an invalid sampled pixel centre;
//   - the welded tiles (exact x, y, z) are watertight along every interior
//     seam line: each edge on a seam line is used by exactly two triangles,
//     one per direction, unless an invalid pixel is within 2 pixels of it;
//     no directed edge is used twice anywhere;
//   - every tile is released once all its seams are merged, and a second
//     fuzzed order gives bit-identical merged seams;
//   - in maxError mode, the final tiles are within maxError of every valid
//     pixel centre of their core (unless refineToMaxError reported a
//     violation it could not fix at an existing vertex).
//
// Heights are fed as TileReader::readHeights would: non-finite values and
// the nodata value become NaN before the block mean; huge finite values
// (1e30, FLT_MAX) and tiny steps (1e-7) pass through.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_case.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  landmesh::fuzz::FuzzCase c = landmesh::fuzz::decodeFuzzCase(data, size);
  static const bool verbose = std::getenv("LANDMESH_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "tile_fuzzer: case: %s\n", landmesh::fuzz::describe(c).c_str());
  const std::string failure = landmesh::fuzz::runFuzzCase(c);
  if (!failure.empty()) {
    std::fprintf(stderr, "tile_fuzzer: INVARIANT VIOLATED: %s\n  case: %s\n", failure.c_str(),
                 landmesh::fuzz::describe(c).c_str());
    std::abort();
  }
  return 0;
}
