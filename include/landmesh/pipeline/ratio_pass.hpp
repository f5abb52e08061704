// --ratio's pass before the run: step 3's budget shared over the whole
// raster (simplify/ratio_budget.hpp). Every tile's window is read as the
// read stage reads it (heights only) and its error curve measured, in
// parallel, in the order the run reads them; then the budget, ratio times
// the raster's grid triangles, is shared out. It holds one window per
// thread and the curves (a few kB per tile).
#pragma once

#include <vector>

#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {

// Whether a run of `config` shares its budget: --ratio with qem (the
// default). Greedy insertion alone (--simplify-method greedy, the fast
// drafts) cannot trade triangles for error as the heap does, and the
// paper's simplifier runs its own stages from the grid mesh: both keep a
// share per tile.
bool sharesRatioBudget(const RunConfig& config);

// Sets ctx->ratioBudget (its tiles in plan order, TilePlan::indexOf) and
// ctx->ratioBudgetSeconds for ctx's run (ratio > 0). A tile whose window
// cannot be read gets no triangles here: the run reads it again and fails
// it, naming the file and the tile. Stops early (an incomplete budget the
// run then never uses) when ctx->config.stop is set.
void shareRatioBudget(RunContext* ctx);

}  // namespace landmesh
