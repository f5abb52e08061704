// The output folder contract: DIR/tiles, DIR/.landmesh (bookkeeping and
// temporary files). A folder that holds anything but a previous landmesh
// run is refused unless forced, so a user's files are never overwritten.
// One process writes a folder at a time: a one-machine run and `landmesh
// finish` hold DIR/.landmesh/lock exclusively, the shards of a sharded run
// hold it shared (and each its own shard's lock), so that nothing removes
// or rewrites files another process is writing (run_lock.hpp).
#pragma once

#include <filesystem>
#include <string>

#include "landmesh/core/status.hpp"
#include "landmesh/io/run_lock.hpp"

namespace landmesh {

// Whether `dir` may take a run: kBadInput naming --out when it is a file,
// or is non-empty and holds no landmesh run and !force. Sets
// `previousRun` when it holds one (DIR/.landmesh). Reads only.
Status checkOutputFolder(const std::filesystem::path& dir, bool force, bool* previousRun);

// Takes DIR/.landmesh/lock (creating DIR/.landmesh) in `mode` without
// waiting. kBadInput, one line starting with `what`, naming the process
// that holds it (pid and host) when it is taken; kRuntime when the lock
// file cannot be made or locked.
Status lockOutputFolder(const std::filesystem::path& dir, RunLock::Mode mode, const std::string& what,
                        RunLock* lock);

// For a one-machine run: checkOutputFolder, then the folder's lock
// (exclusive, held in `lock` until the run ends), then DIR/tiles and
// DIR/.landmesh/tmp are created. A previous run's outputs are removed first
// (a new run starts clean; the lock file stays), except with `resume`,
// which keeps the tiles and the manifest and removes only what is rewritten
// at the end (report.json, scene.wrl) and stale temporary files; --resume
// into a sharded run's folder is kBadInput (its shards resume, not it).
// kRuntime when a folder cannot be created.
Status prepareOutputFolder(const std::filesystem::path& dir, bool force, bool resume, RunLock* lock);

}  // namespace landmesh
