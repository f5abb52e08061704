// The bookkeeping of a sharded run in its shared output folder, and of the
// folder's run lock.
//
// Shards run on different machines that share nothing but DIR (NFS, Lustre):
// no shared memory, no lock but the file system's own. So every shard owns
// its own files and never writes another's, every file is written under a
// temporary name and renamed (or linked) into place, and the one file all
// shards share, sharded.json, is created once by whichever shard comes first
// (link(2) fails on an existing name, atomically, on every POSIX and NFS
// file system) and only read after that.
//
//   DIR/.landmesh/lock                 the folder's run lock (run_lock.hpp):
//                                      exclusive for a one-machine run and
//                                      for finish, shared by running shards
//   DIR/.landmesh/sharded.json         what every shard must share: version,
//                                      shard count, byte-changing options
//   DIR/.landmesh/shards/K/lock        shard K's own lock (exclusive)
//   DIR/.landmesh/shards/K/state.json  running, complete or failed; host,
//                                      pid, times, its 3D Tiles parents
//   DIR/.landmesh/shards/K/run.json,   its tiles (manifest.hpp)
//                          manifest.jsonl
//   DIR/.landmesh/shards/K/seams/R_C.seam   seam sides of its border tiles
//   DIR/.landmesh/shards/K/pieces/R_C.piece 3D Tiles pieces of its blocks
//                                      (level m keys), for finish
//   DIR/.landmesh/shards/K/tmp/        its temporary files
//
// A shard's state.json says "complete" only after every one of its files
// (tiles, seams, pieces, manifest lines) is in place, so a shard killed at
// any moment is never taken for finished.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "landmesh/core/status.hpp"
#include "landmesh/io/run_lock.hpp"
#include "landmesh/pipeline/tile_work.hpp"

namespace landmesh {

std::filesystem::path folderLockPath(const std::filesystem::path& outDir);
std::filesystem::path shardedRunPath(const std::filesystem::path& outDir);

// Where shard `index`'s files live under `outDir`.
struct ShardPaths {
  std::filesystem::path folder, lock, state, seams, pieces, tmp;
  static ShardPaths of(const std::filesystem::path& outDir, int index);
  std::filesystem::path seamFile(TileKey tile) const;
  std::filesystem::path pieceFile(TileKey block) const;
  // Creates folder, seams, pieces and tmp. kRuntime naming the folder.
  Status create() const;
};

// Records `record` (an object: "version", "shards", "options" mapping each
// byte-changing option, named as on the command line, to its value) as the
// sharded run of `outDir`, or, when another shard recorded one first,
// compares with it: kBadInput naming the first option that differs (or the
// version, or the shard count), in one line starting with `what` (e.g.
// "--shard 2/4"). `tmpDir` holds the temporary file (same file system).
Status recordShardedRun(const std::filesystem::path& outDir, const std::filesystem::path& tmpDir,
                        const nlohmann::json& record, const std::string& what);
// The record of `outDir`'s sharded run; kBadInput "no sharded run" when absent.
Status readShardedRun(const std::filesystem::path& outDir, nlohmann::json* record);

struct ShardState {
  enum class Phase { kRunning, kComplete, kFailed };
  int index = 0, count = 1;
  Phase phase = Phase::kRunning;
  std::string host;
  long pid = 0;
  std::string started, ended;  // local time, "YYYY-MM-DD HH:MM:SS"
  double seconds = 0;          // wall time of the shard's last run
  double cpuSeconds = 0;       // user + system CPU time of that run
  int64_t tiles = 0;           // its own tiles
  int64_t haloComputed = 0;    // neighbours' tiles it meshed for their seams
  int64_t haloRead = 0;        // neighbours' seams it read from their shards
  std::string error;           // why it failed (one line), empty otherwise
  nlohmann::json figures;      // how it ran: per-stage thread seconds, waiting tiles, spills
  // Its 3D Tiles parents (levels 1 .. m): level and result.
  std::vector<std::pair<int, TileResult>> parents;

  static const char* phaseName(Phase p);
};

nlohmann::json shardStateToJson(const ShardState& s);
// false when `j` is not a shard state.
bool parseShardState(const nlohmann::json& j, ShardState* s);
// Writes state.json atomically (through paths.tmp). kRuntime naming it.
Status writeShardState(const ShardPaths& paths, const ShardState& s);
// kRuntime naming state.json when it is absent or unreadable.
Status readShardState(const ShardPaths& paths, ShardState* s);

// The states of all `count` shards of `outDir`, when every one is complete.
// Otherwise kBadInput, one line naming the shards that failed (with the
// first reason), are still running (with who runs them), were stopped
// before they finished, or never ran.
Status checkShardsComplete(const std::filesystem::path& outDir, int count, std::vector<ShardState>* states);

// Who runs a shard of `outDir` now: "shard K (pid P on host H)" for the
// first shard whose lock is held; empty when none is.
std::string describeRunningShard(const std::filesystem::path& outDir);

}  // namespace landmesh
