// The scene-wide files of a run, written after its last tile: they only
// ever describe a complete run.
#pragma once

#include <vector>

#include "lod_levels.hpp"
#include "preview_stream.hpp"
#include "run_report.hpp"

namespace landmesh {

// When every tile (leaves and parents) is done and none failed: with 3D
// Tiles, tileset.json over all levels and index.html (its browser viewer);
// with VRML, scene.wrl (an Inline per written tile); and preview.png
// (committed from `preview`). A failure is recorded in `totals` as fatal,
// naming the file or the 3D Tiles level; after a tile failed nothing is
// written (report.json lists it, and --resume writes these files).
// Returns every level's results (the leaves first, then the parent levels
// that were checked), for report.json.
std::vector<std::vector<TileResult>> writeSceneFiles(const RunContext& ctx, const LodLevels& lod, RunTotals& totals,
                                                     PreviewStream& preview);

}  // namespace landmesh
