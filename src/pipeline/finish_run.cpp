#include "landmesh/pipeline/finish_run.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "landmesh/io/atomic_file.hpp"
#include "landmesh/io/shard_codec.hpp"
#include "lod_levels.hpp"
#include "output_folder.hpp"
#include "preview_stream.hpp"
#include "scene_files.hpp"
#include "shard_run.hpp"

namespace landmesh {
namespace fs = std::filesystem;

namespace {

// Builds the 3D Tiles levels above the shard blocks (level m), depth first
// from the root, so that at most a few pieces per level and thread are held.
class LevelsAboveBlocks {
 public:
  LevelsAboveBlocks(const fs::path& outDir, const TilePlan& leaves, const ShardPlan& shards, LodLevels& lod)
      : outDir_(outDir), leaves_(leaves), shards_(shards), lod_(lod) {}

  // Parent `key` of level `level` (> m): built, written, recorded in
  // lod.results; its piece for its own parent (none for the root).
  LodChild build(int level, TileKey key) {
    const RunContext& ctx = *lod_.contexts[static_cast<std::size_t>(level) - 1];
    const TilePlan& childPlan = level - 1 == 0 ? leaves_ : lod_.contexts[static_cast<std::size_t>(level) - 2]->plan;
    LodJob job;
    job.key = key;
    for (int64_t r = 2 * key.row; r < std::min(2 * key.row + 2, childPlan.Nh); ++r)
      for (int64_t c = 2 * key.col; c < std::min(2 * key.col + 2, childPlan.Nw); ++c) job.children.push_back({{r, c}, {}, {}});
    oneapi::tbb::parallel_for(std::size_t{0}, job.children.size(), [&](std::size_t i) {
      LodChild& child = job.children[i];
      child = level - 1 == shards_.blockLevel ? readBlockPiece(child.key) : build(level - 1, child.key);
    });
    const bool top = level == shards_.lodTopLevel;
    LodChild next;
    next.key = key;
    ResultPtr result = buildParentTile(ctx, job, top ? nullptr : &next);
    lod_.results[static_cast<std::size_t>(level) - 1][static_cast<std::size_t>(ctx.plan.indexOf(key))] = *result;
    if (!top && !result->status.isOk()) next.status = result->status;
    return next;
  }

 private:
  LodChild readBlockPiece(TileKey block) {
    LodChild child;
    child.key = block;
    const fs::path file = ShardPaths::of(outDir_, shards_.shardOfBlock(block.row, block.col)).pieceFile(block);
    std::string bytes;
    auto piece = std::make_shared<LodPiece>();
    Status s = readFile(file, &bytes);
    if (s.isOk()) s = unpackLodPiece(bytes, piece.get()).withContext(file.string());
    if (s.isOk() && !(piece->key == block)) s = Status::runtime(file.string() + ": holds another block's piece");
    child.status = s;
    if (s.isOk()) child.piece = std::move(piece);
    return child;
  }

  fs::path outDir_;
  const TilePlan& leaves_;
  const ShardPlan& shards_;
  LodLevels& lod_;
};

// Sums of the shards' per-stage thread seconds, and their largest waits.
struct ShardFigures {
  nlohmann::json stages = nlohmann::json::object();
  std::size_t maxWaiting = 0;
  double maxWaitingMb = 0;
  int64_t spilled = 0;
};

ShardFigures sumFigures(const std::vector<ShardState>& states) {
  ShardFigures f;
  for (const ShardState& s : states) {
    const nlohmann::json stages = s.figures.value("stage_thread_seconds", nlohmann::json::object());
    for (const auto& [stage, seconds] : stages.items()) {
      const double sum = f.stages.value(stage, 0.0) + seconds.get<double>();
      f.stages[stage] = sum;
    }
    const nlohmann::json tiles = s.figures.value("tiles", nlohmann::json::object());
    f.maxWaiting = std::max(f.maxWaiting, tiles.value("max_waiting_for_neighbours", std::size_t{0}));
    f.maxWaitingMb = std::max(f.maxWaitingMb, tiles.value("max_waiting_mb", 0.0));
    f.spilled += tiles.value("spilled", int64_t{0});
  }
  return f;
}

nlohmann::json shardsJson(const std::vector<ShardState>& states) {
  nlohmann::json list = nlohmann::json::array();
  for (const ShardState& s : states)
    list.push_back({{"shard", s.index},
                    {"host", s.host},
                    {"pid", s.pid},
                    {"started", s.started},
                    {"ended", s.ended},
                    {"seconds", s.seconds},
                    {"cpu_seconds", s.cpuSeconds},
                    {"tiles", s.tiles},
                    {"halo_computed", s.haloComputed},
                    {"halo_read", s.haloRead}});
  return list;
}

}  // namespace

Status finishShardedRun(const FinishConfig& fc, RunOutcome* outcome) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path outDir = fc.outDir;
  nlohmann::json record;
  LANDMESH_RETURN_IF_ERROR(readShardedRun(outDir, &record));
  RunConfig config;
  config.outDir = fc.outDir;
  config.threads = fc.threads;
  config.quiet = fc.quiet;
  config.commandLine = fc.commandLine;
  LANDMESH_RETURN_IF_ERROR(configFromShardedRun(record, shardedRunPath(outDir).string(), &config));
  const int count = record["shards"].get<int>();
  RunLock lock;  // no shard, no other run or finish while this one writes
  LANDMESH_RETURN_IF_ERROR(lockOutputFolder(outDir, RunLock::Mode::kExclusive, "finish", &lock));
  RunContext ctx;
  LANDMESH_RETURN_IF_ERROR(makeRunContext(config, &ctx).withContext("finish"));
  std::error_code ec;
  fs::create_directories(ctx.tmpDir, ec);
  if (ec) return Status::runtime("cannot create " + ctx.tmpDir.string() + ": " + ec.message());
  LANDMESH_RETURN_IF_ERROR(recordShardedRun(outDir, ctx.tmpDir, shardedRunRecord(ctx, count), "finish"));
  // report.json names the inputs as the first shard was given them.
  const nlohmann::json given = record.value("given", nlohmann::json::object());
  if (given.value("--dsm", "") != "") ctx.dsm.path = given["--dsm"].get<std::string>();
  if (ctx.ortho && given.value("--ortho", "") != "") ctx.ortho->path = given["--ortho"].get<std::string>();
  std::vector<ShardState> states;
  LANDMESH_RETURN_IF_ERROR(checkShardsComplete(outDir, count, &states));
  ShardPlan shards;
  LANDMESH_RETURN_IF_ERROR(makeShardPlan(ctx.plan, count, config.formats.tiles3d, &shards));

  // Every tile, from the manifest of the shard that wrote it.
  RunTotals totals(ctx.plan);
  for (int k = 0; k < count; ++k) {
    const ShardPaths paths = ShardPaths::of(outDir, k);
    std::map<int64_t, TileResult> records;
    const ManifestLocation where{paths.folder, ctx.tilesDir, paths.tmp, ""};
    LANDMESH_RETURN_IF_ERROR(Manifest::readRecords(where, ctx.plan, &records));
    for (int64_t i = 0; i < ctx.plan.tileCount(); ++i) {
      if (shards.shardOf(ctx.plan.keyOf(i)) != k) continue;
      auto r = records.find(i);
      if (r == records.end())
        return Status::badInput("finish: shard " + std::to_string(k) + " says it is complete but its manifest lacks tile " +
                                ctx.plan.keyOf(i).name() + " (run it again: rm -r " + paths.folder.string() +
                                ", then landmesh run ... --shard " + std::to_string(k) + "/" + std::to_string(count) + ")");
      totals.add(r->second);
    }
  }
  const ShardFigures figures = sumFigures(states);
  totals.noteWaiting(figures.maxWaiting, static_cast<std::size_t>(figures.maxWaitingMb * (1 << 20)));
  for (int64_t i = 0; i < figures.spilled; ++i) totals.noteSpilled();

  const int threads = config.threads > 0 ? config.threads : oneapi::tbb::info::default_concurrency();
  oneapi::tbb::global_control parallelism(oneapi::tbb::global_control::max_allowed_parallelism,
                                          static_cast<std::size_t>(threads));
  LodLevels lod;
  if (config.formats.tiles3d) {
    LANDMESH_RETURN_IF_ERROR(makeLodLevels(ctx, &lod));
    for (const ShardState& s : states)
      for (const auto& [level, r] : s.parents) {
        const TilePlan& p = lod.contexts[static_cast<std::size_t>(level) - 1]->plan;
        lod.results[static_cast<std::size_t>(level) - 1][static_cast<std::size_t>(p.indexOf(r.key))] = r;
      }
    if (shards.blockLevel < shards.lodTopLevel) {
      LevelsAboveBlocks above(outDir, ctx.plan, shards, lod);
      above.build(shards.lodTopLevel, {0, 0});
    }
  }
  PreviewStream preview(ctx);
  for (int64_t i = 0; i < ctx.plan.tileCount(); ++i) preview.tileDone(ctx.plan.keyOf(i));
  const std::vector<std::vector<TileResult>> levels = writeSceneFiles(ctx, lod, totals, preview);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome->report = buildReport(ctx, totals, threads, 0, seconds);
  outcome->report["seconds"]["per_stage_thread_seconds"] = figures.stages;
  outcome->report["seconds"]["finish"] = seconds;
  double shardSeconds = 0;
  for (const ShardState& s : states) shardSeconds = std::max(shardSeconds, s.seconds);
  outcome->report["seconds"]["total"] = shardSeconds + seconds;  // the longest shard, then finish
  outcome->report["shards"] = shardsJson(states);
  if (config.formats.tiles3d) outcome->report["lod_levels"] = lodLevelsJson(lod, levels);
  const Status reportStatus = writeFileAtomic(outDir / "report.json", ctx.tmpDir, outcome->report.dump(2) + "\n");
  outcome->summary = "finish: " + std::to_string(count) + " shards, " + summaryLine(ctx, totals, seconds);
  if (!totals.fatalStatus().isOk()) return totals.fatalStatus();
  if (!reportStatus.isOk()) return reportStatus;
  return totals.failureStatus();
}

}  // namespace landmesh
