// The whole run: validate inputs, plan, stream every tile through the flow
// graph (read window -> grid mesh -> simplify -> cut -> seam merge -> write),
// then write the scene root and report.json.
#pragma once

#include <nlohmann/json.hpp>

#include "landmesh/core/status.hpp"
#include "landmesh/pipeline/run_config.hpp"

namespace landmesh {

struct RunOutcome {
  nlohmann::json report;   // what report.json holds
  std::string summary;     // one line for the log
  // Stopped by RunConfig::stop before every tile was done: no report.json.
  bool interrupted = false;
  int64_t tilesDone = 0, tilesTotal = 0;  // tiles finished (this run or before) and the plan's
};

// Runs landmesh. Returns kBadInput (exit 2) before any work for bad options
// or inputs, with one line naming the file or option; kRuntime (exit 1)
// when tiles failed (each named in report.json and in the message), after
// the other tiles were finished; ok otherwise (also when interrupted by
// RunConfig::stop: then outcome->interrupted). No process-wide side effect
// (allocator settings are the application's: see RunConfig::afterTile).
Status runLandmesh(const RunConfig& config, RunOutcome* outcome);

// The tiling plan of a DSM as JSON (for `landmesh plan`). With `shards` >
// 0, also how a sharded run of that many shards splits it ("shards": block
// level, tiles and halo per shard; `levelsOfDetail`: the run writes 3D
// Tiles, which the split weighs); kBadInput naming --shards when there are
// more shards than tiles.
Status planJson(const std::string& dsmPath, const TilingParams& tiling, int shards, bool levelsOfDetail,
                nlohmann::json* out);

}  // namespace landmesh
