// One shard of a sharded run (`landmesh run --shard K/N`), before and after
// its tiles go through the flow graph (run_landmesh.cpp runs the graph in
// between). Everything a shard writes is its own (shard_folder.hpp).
#pragma once

#include <atomic>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "landmesh/io/run_lock.hpp"
#include "landmesh/io/shard_codec.hpp"
#include "landmesh/pipeline/manifest.hpp"
#include "landmesh/pipeline/shard_folder.hpp"
#include "landmesh/pipeline/shard_scope.hpp"
#include "landmesh/pipeline/tile_stages.hpp"
#include "lod_levels.hpp"
#include "run_report.hpp"

namespace landmesh {

// What every shard of one run must share, each entry named as on the
// command line: the version, the shard count, and every option that
// changes output bytes (inputs with their absolute path, size and
// modification time). The file sharded.json holds it.
nlohmann::json shardedRunRecord(const RunContext& ctx, int shardCount);
// The run configuration a sharded run's record describes (for finish):
// inputs, tiling, simplification, seams, formats, compression, JPEG quality.
// kBadInput naming the record when it lacks an entry.
Status configFromShardedRun(const nlohmann::json& record, const std::string& recordPath, RunConfig* config);

class ShardRun {
 public:
  explicit ShardRun(ShardSpec spec) : spec_(spec) {}

  // Before any work: plans the shards, checks the folder (kBadInput: a
  // file, a non-empty non-landmesh folder without --force, a one-machine
  // run's folder), takes the folder's lock shared and the shard's own
  // exclusively (kBadInput naming who holds either), records or checks the
  // options every shard shares (kBadInput naming the first that differs).
  // Sets `complete` when the shard finished before (then nothing is to be
  // done). Points ctx->tmpDir at the shard's own temporary folder.
  Status open(RunContext* ctx, bool* complete);
  // state.json says "running" (host, pid, start time).
  Status markRunning();
  // state.json says "complete" (when `outcome` is ok) or "failed" with its
  // message; the shard's own 3D Tiles parents (levels 1 .. m of `lod`) and
  // how it ran (per-stage thread seconds, waiting tiles, spills, halo) go
  // with it. kRuntime naming state.json when it cannot be written.
  Status close(const RunTotals& totals, const LodLevels& lod, double seconds, const Status& outcome);

  const ShardSpec& spec() const { return spec_; }
  const ShardPlan& shards() const { return shards_; }
  const ShardScope& scope() const { return scope_; }
  ManifestLocation manifestLocation() const;
  std::string what() const { return "--shard " + spec_.text(); }

  // Whether own edge tile `index`'s seam image is parked.
  bool seamParked(int64_t index) const;
  // Parks own edge tile `tile`'s seam sides for the neighbour shards.
  Status parkSeams(TileKey tile, const SeamSides& sides) const;
  // A halo tile's seam sides as its shard parked them; false (and nothing
  // read) when that shard has not parked them (yet).
  bool readParkedSeams(TileKey halo, SeamSides* sides);
  // Parks a 3D Tiles piece of one of the shard's blocks (level m) for finish.
  Status parkPiece(const LodPiece& piece) const;
  // A halo tile meshed here for its seams.
  void noteHaloComputed() { ++haloComputed_; }

 private:
  ShardSpec spec_;
  ShardPlan shards_;
  ShardScope scope_;
  ShardPaths paths_;
  TilePlan plan_;
  std::filesystem::path outDir_;
  RunLock folderLock_, shardLock_;
  ShardState state_;
  std::atomic<int64_t> haloComputed_{0}, haloRead_{0};
  double cpuAtStart_ = 0;
};

// User + system CPU seconds of this process so far.
double processCpuSeconds();

}  // namespace landmesh
