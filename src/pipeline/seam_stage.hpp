// The seam-merge stage's work for one cut tile (step 5, serial in the graph).
#pragma once

#include <vector>

#include "landmesh/pipeline/seam_board.hpp"
#include "landmesh/pipeline/tile_stages.hpp"
#include "run_report.hpp"

namespace landmesh {

// Adds `parked` to the board, which merges every seam it completes, then
// keeps the waiting tiles' packed bytes within --park-mb: the tiles that
// will wait longest are spilled to DIR/.landmesh/tmp first. Returns the
// tiles whose seams are all merged, in tile index order. A merge that throws
// is fatal for the run (in `totals`); a spill that fails fails that tile,
// naming it and the file.
std::vector<WritePtr> seamStage(const RunContext& ctx, SeamBoard& board, ParkedPtr parked, RunTotals& totals);

}  // namespace landmesh
