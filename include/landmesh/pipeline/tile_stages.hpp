// The per-tile work of each stage of the flow graph, as plain functions (no
// TBB here: src/pipeline/run_landmesh.cpp wires them). Each takes the
// tile's message, does its step, and records its status and time; a stage
// given a failed tile passes it on untouched.
#pragma once

#include <filesystem>
#include <optional>

#include "landmesh/core/raster_frame.hpp"
#include "landmesh/geo/georeference.hpp"
#include "landmesh/io/preview_image.hpp"
#include "landmesh/pipeline/run_config.hpp"
#include "landmesh/pipeline/tile_work.hpp"
#include "landmesh/simplify/ratio_budget.hpp"
#include "landmesh/tiling/raster_source.hpp"

namespace landmesh {

// What every stage needs to know about the run (read-only while it runs).
struct RunContext {
  RunConfig config;
  TilePlan plan;
  RasterFrame frame;
  RasterInfo dsm;
  std::optional<RasterInfo> ortho;
  std::filesystem::path outDir, tilesDir, tmpDir;
  double origin[3] = {0, 0, 0};  // DSM west, south, 0 (CRS units)
  PreviewGrid preview;           // preview.png's pixel grid
  int level = 0;                 // 0: the run's tiles; L > 0: a 3D Tiles parent level (2^L coarser)
  // With 3D Tiles: the DSM's (E, N, H) to ECEF. Its glb files are then
  // written in each tile's own frame (geo/globe_tile.hpp), not the raster frame.
  std::optional<Georeference> globe;
  // --update: a file whose bytes would not change is not written again
  // (writeFileIfChanged), so that it keeps its modification time.
  bool keepUnchangedFiles = false;
  // One-machine 3D Tiles runs: every tile's piece for its parent is stored
  // in DIR/.landmesh/pieces/L (update_run.hpp), so that --update rebuilds a
  // parent without computing its unchanged children again.
  bool storeLodPieces = false;
  // --ratio: the budget shared over the raster (pipeline/ratio_pass.hpp),
  // a TileBudget per tile in plan order; empty until the pass has run.
  RatioAllocation ratioBudget;
  double ratioBudgetSeconds = 0;  // the pass's thread CPU seconds

  // --ratio: tile k's share of ratioBudget (null when there is none).
  const TileBudget* budgetOf(TileKey k) const;
  // The core of tile k in the raster frame (metres, pixel edges).
  Rect coreGround(TileKey k) const;
  CutSides cutSides(TileKey k) const;
  SeamLine seamLine(TileKey k, Side side) const;
  // Whether tiles stream column by column (north to south, then the next
  // column east) instead of row by row: when the raster has fewer rows of
  // tiles than columns, so that the tiles waiting for a neighbour (one row
  // or one column of them, and as many 3D Tiles pieces per level) are the
  // shorter side's; and only when the DSM and the orthophoto are stored in
  // blocks narrower than the raster (tiled GeoTIFF): a striped raster read
  // column by column would decode each strip once per column of tiles.
  bool streamsByColumns() const;
};

// The context of a run of `config`: its inputs inspected and validated
// (kBadInput naming the file or option), its plan, frame, origin, folders
// (tmpDir: DIR/.landmesh/tmp) and preview grid; --crs applied and, with 3D
// Tiles, the transformation to the globe resolved (kBadInput for no CRS or
// a missing geoid grid).
Status makeRunContext(const RunConfig& config, RunContext* ctx);

// With 3D Tiles of a DSM whose CRS names no vertical datum (heights taken
// as ellipsoidal): one note on stderr saying so, unless --quiet.
void noteAssumedHeights(const RunContext& ctx);

// Step 1: reads the tile's mesh window (heights; colours when there is an
// ortho and colour is weighted). On failure the status names file and tile.
void readStage(const RunContext& ctx, TileReader& reader, DenseTile& tile);
// Step 2: the grid mesh.
void meshStage(const RunContext& ctx, DenseTile& tile);
// Step 3: simplification (a no-op when config.simplify is false).
void simplifyStage(const RunContext& ctx, DenseTile& tile);
// Step 4: cut at the core, measure the error, pin seam ends, extract the
// seam sides and pack the mesh. The dense data is released.
ParkedPtr cutStage(const RunContext& ctx, DenseTile& tile);
// Step 5's second half: unpacks the tile's mesh and applies its merged
// seams in the order west, east, north, south, then restores the vertical
// error bound (refineToMaxError) in --max-error mode, and with --ratio the
// tile's budget bound (RunContext::budgetOf). Measures the final
// mesh's error against the core's pixels into `error` (if non-null).
// Releases the packed bytes. The window's heights go to `grid` if non-null.
Status stitchStage(const RunContext& ctx, WriteJob& job, TileMesh* mesh, VerticalError* error = nullptr,
                   HeightGrid* grid = nullptr);
// Step 5 (stitchStage), step 6 (texture), then the writers (none when
// !writeFiles: a tile an earlier run wrote, computed again for its parent).
// With `piece`, also what the tile's 3D Tiles parent needs (lod_parent.hpp).
ResultPtr writeStage(const RunContext& ctx, TileReader* reader, WriteJob& job, LodChild* piece = nullptr,
                     bool writeFiles = true);
// 3D Tiles parent `job.key` of level ctx.level >= 1 (ctx: makeLevelContext's):
// builds it from its children (buildLodParent, error bound ctx's maxError),
// writes tiles/lodL/R_C.glb (and its .jpg), and, with `next`, its own piece
// for its parent. A failed child fails the parent, naming the child.
ResultPtr lodStage(const RunContext& ctx, const LodJob& job, LodChild* next);

}  // namespace landmesh
