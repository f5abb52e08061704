// The project's own evaluator of a run's output folder: what a careful user
// checks with an independent tool, measured against the input rasters.
//
// It reads DIR/report.json (origin, plan, options) and every DIR/tiles/*.obj
// (with its .mtl and texture JPEG), welds vertices across tiles by exact
// parsed coordinates, and measures
//   - topology: boundary, non-manifold and mis-oriented edges, cracks (inner
//     boundary edges that are neither on the raster hull nor a nodata rim),
//     T-junctions, flipped and degenerate triangles;
//   - coverage of the sampled DSM grid (every triangle rasterised over the
//     sampled pixel centres, ties on shared edges broken by a tiny shift of
//     the test point towards the raster interior);
//   - vertical error |mesh z - DSM z| at every covered valid pixel centre,
//     overall and split into the seam band around core boundaries vs the rest
//     (with --fill-holes: at the DSM's own valid pixels; the filled ones apart);
//   - texture error: each tile's JPEG sampled through the interpolated (u, v),
//     compared with the orthophoto at the same ground point.
//
// Units: metres for positions and errors (the OBJ "raster frame" of
// docs/contracts.md: x east of the DSM's west edge, y north of its south edge), sampled
// pixels for distances on the grid, 0..255 per channel for colour.
// The DSM is reduced to the sampled grid one strip of s rows at a time; the
// sampled grid, the orthophoto and all meshes are held in memory, so this is
// meant for test and benchmark sizes (a few thousand pixels square).
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "landmesh/core/status.hpp"

namespace landmesh {

struct EvalOptions {
  std::string outDir;     // the run's output folder (holds report.json and tiles/)
  std::string dsmPath;    // the DSM the run was made from
  std::string orthoPath;  // the orthophoto; empty: no texture measurement
  // Sampling rate s of the run. 0: take options.sampling from report.json
  // (1 if absent). A value that contradicts report.json is bad input.
  int sampling = 0;
  int seamBand = 2;  // sampled pixels each side of a core boundary counted as "seam"
  // --fill-holes of the run, sampled pixels. -1: take options.fill_holes
  // from report.json (0 if absent). With PX > 0 the whole sampled DSM is
  // filled as the run fills it (fillSmallHoles, all at once, no tiles):
  // topology and coverage are checked against the filled grid, the vertical
  // error on the originally valid pixels only, and the filled pixels' error
  // against their filled heights separately.
  int fillHoles = -1;
};

struct EvalReport {
  // Sizes.
  int64_t tiles = 0;         // OBJ files read
  int64_t missingTiles = 0;  // tiles of report.json's plan with no R_C.obj
  int64_t vertices = 0;      // after welding across tiles
  int64_t triangles = 0;

  // Topology (on welded vertices).
  int64_t boundaryEdges = 0;     // edges with one triangle
  // Boundary edges not on one side of the raster hull (the rectangle through
  // the outermost sampled pixel centres, 1e-6 m) and not within 1.5 sampled
  // pixels of an invalid sampled pixel centre (a nodata rim).
  int64_t cracks = 0;
  int64_t nonManifoldEdges = 0;  // edges with more than two triangles
  int64_t misorientedEdges = 0;  // edges with two triangles using them in the same direction
  int64_t flipped = 0;           // clockwise seen from above (negative projected area)
  int64_t degenerate = 0;        // zero projected area, or a repeated welded vertex
  // (vertex, boundary edge) pairs with the vertex strictly inside the edge,
  // within 1e-6 m of its line in x-y (the OBJ writer rounds x, y to 1e-6 m).
  int64_t tJunctions = 0;
  // Triangles with an invalid (nodata) sampled pixel centre in their closed
  // projection (as a vertex, on an edge or inside).
  int64_t nodataTouching = 0;

  // Coverage of the sampled grid.
  int64_t validPixels = 0;
  int64_t interiorPixels = 0;  // valid pixels whose 8 neighbours are valid
  int64_t coveredOnce = 0;     // interior pixels covered by exactly one triangle
  int64_t uncovered = 0;       // interior pixels covered by none
  int64_t coveredTwice = 0;    // interior pixels covered by two or more
  int64_t overlapOther = 0;    // valid pixels (interior or not) covered more than once

  // Vertical error, metres, over every (triangle, covered valid pixel) sample;
  // NaN (null in JSON) when a part has no samples.
  int64_t errorSamples = 0;
  double rmse = 0, maxError = 0;  // all samples
  double rmseSeam = 0, maxErrorSeam = 0;          // pixels within seamBand of a core boundary
  double rmseInterior = 0, maxErrorInterior = 0;  // all other pixels
  // With fillHoles: pixels of the sampled DSM filled, and the mesh's error
  // there against the filled heights (not counted in rmse / maxError, which
  // measure the DSM's own heights only).
  int64_t filledPixels = 0;
  double rmseFilled = 0, maxErrorFilled = 0;

  // Texture error, 0..255 per channel (mean over samples and channels); NaN
  // when nothing was compared (no orthophoto, untextured run).
  int64_t texturedTiles = 0;   // tiles whose .mtl names a texture that was read
  int64_t textureSamples = 0;  // covered pixels compared with the orthophoto
  double textureMeanAbs = 0;
  double textureWorstTileMeanAbs = 0;

  // One JSON object, snake_case keys; measures without samples are null.
  nlohmann::json toJson() const;
};

// Evaluates the output folder `options.outDir`. Returns kBadInput with a
// message naming the file for a missing or unreadable report.json, OBJ, MTL,
// texture JPEG, DSM or orthophoto, and for a report.json whose plan does not
// match the DSM; kRuntime only for unexpected I/O failures. On success `out`
// is fully overwritten.
Status evaluateRun(const EvalOptions& options, EvalReport* out);

}  // namespace landmesh
