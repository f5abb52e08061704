// The flow graph of the leaves (and, with 3D Tiles, their parents), as the
// runs of run_landmesh.cpp and update_run.cpp use it. Private to pipeline/.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "landmesh/pipeline/manifest.hpp"
#include "landmesh/pipeline/progress.hpp"
#include "landmesh/pipeline/tile_stages.hpp"
#include "lod_levels.hpp"
#include "preview_stream.hpp"
#include "run_report.hpp"

namespace landmesh {

class ShardRun;
class StoredSides;

// Streams the tiles `toCompute` (in the order they are to be read) through
// the flow graph. Tiles in `finished` (an earlier run's records) that are
// computed only for their seams or their parent are not written again;
// finished tiles not in `toCompute` are counted as they are. Newly written
// tiles go to `manifest` (when non-null), every tile to `totals`,
// `progress` and `preview` (when non-null). With `lod` levels, the parents
// are built in the same graph (every tile must then be in `toCompute`). A
// shard (`shard`) computes and writes its own tiles and takes its halo's
// parked seams; one whose blocks' pieces go on to finish (`parkPieces`)
// parks its top level's. With `stored` (--update), the tiles it names give
// their stored seam sides instead of being computed, and are not written.
// One-machine 3D Tiles runs: records in `result` the hashes of the pieces
// parent `job` was built from and stores the parent's own piece (`next`,
// null at the root) in DIR/.landmesh/pieces (update_run.hpp).
void keepParentPiece(const RunContext& ctx, const LodJob& job, TileResult& result, LodChild* next);

void runGraph(const RunContext& ctx, const std::vector<int64_t>& toCompute, const std::map<int64_t, TileResult>& finished,
              Manifest* manifest, RunTotals& totals, Progress& progress, std::size_t tokens, LodLevels* lod,
              PreviewStream* preview, ShardRun* shard = nullptr, bool parkPieces = false,
              const StoredSides* stored = nullptr);

}  // namespace landmesh
