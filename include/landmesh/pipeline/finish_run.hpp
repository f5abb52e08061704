// `landmesh finish`: completes a sharded run once all its shards are done.
//
// Every shard (`landmesh run --shard K/N`) wrote its own tiles, its blocks'
// levels of detail and, for the levels above, its blocks' 3D Tiles pieces
// into the shared output folder (shard_folder.hpp). finish checks that every
// shard is complete, builds the 3D Tiles levels above the shard blocks from
// those pieces, and writes the scene-wide files a one-machine run writes at
// its end: scene.wrl, tileset.json, index.html, preview.png and report.json
// (every tile's figures, and each shard's time, CPU and host). They have
// the bytes of a one-machine run of the same inputs and options, except
// what in report.json says how the run went (command, seconds, threads,
// memory, waiting tiles, and its "shards" list).
#pragma once

#include <string>

#include "landmesh/core/status.hpp"
#include "landmesh/pipeline/run_landmesh.hpp"

namespace landmesh {

struct FinishConfig {
  std::string outDir;
  int threads = 0;  // 0: all cores
  bool quiet = false;
  std::string commandLine;  // for the report
};

// kBadInput (exit 2), one line, nothing written: the folder holds no
// sharded run; another process is writing it (a shard still running, a
// one-machine run, another finish: named with pid and host); a shard
// failed, was stopped before it finished, or never ran (each named); the
// inputs changed since the shards ran. kRuntime (exit 1) when a file cannot
// be read or written, or a 3D Tiles parent cannot be built (named).
Status finishShardedRun(const FinishConfig& config, RunOutcome* outcome);

}  // namespace landmesh
