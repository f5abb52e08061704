#include "shard_run.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cstring>

#include "landmesh/io/atomic_file.hpp"
#include "landmesh/pipeline/progress.hpp"
#include "output_folder.hpp"

namespace landmesh {
namespace fs = std::filesystem;

double processCpuSeconds() {
  rusage u;
  std::memset(&u, 0, sizeof u);
  getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(u.ru_utime) + s(u.ru_stime);
}

nlohmann::json shardedRunRecord(const RunContext& ctx, int shardCount) {
  const RunConfig& c = ctx.config;
  const nlohmann::json fingerprint = runFingerprint(ctx);  // the inputs' path, size and modification time
  std::string formats;
  for (const std::string& f : formatNames(c.formats)) formats += (formats.empty() ? "" : ",") + f;
  return {{"version", LANDMESH_VERSION},
          {"shards", shardCount},
          // The inputs as the shard was given them, for report.json (not
          // compared: shards may name the same file differently).
          {"given", {{"--dsm", c.dsmPath}, {"--ortho", c.orthoPath}}},
          {"options",
           {{"--dsm", fingerprint["dsm"]},
            {"--ortho", fingerprint["ortho"]},
            {"--tile-size", c.tiling.tileSize},
            {"--overlap", c.tiling.overlap},
            {"--sampling", c.tiling.sampling},
            {"--no-simplify", !c.simplify},
            {"--max-error", c.simplifyOptions.maxError},
            {"--ratio", c.simplifyOptions.ratio > 0 ? nlohmann::json(c.simplifyOptions.ratio) : nlohmann::json()},
            {"--simplify-method", simplifyMethodName(c.simplifyOptions.method)},
            {"--color-weight", c.simplifyOptions.colorWeight},
            {"--stitch-epsilon", c.stitchOptions.epsilon},
            {"--formats", formats},
            {"--glb-compression", glbCompressionName(c.glb)},
            {"--jpeg-quality", c.jpegQuality},
            {"--fill-holes", c.fillHoles},
            {"--crs", c.geo.crs},
            {"--vertical-crs", c.geo.verticalCrs}}}};
}

Status configFromShardedRun(const nlohmann::json& record, const std::string& recordPath, RunConfig* config) {
  try {
    const nlohmann::json& o = record.at("options");
    RunConfig c;
    c.dsmPath = o.at("--dsm").at("path").get<std::string>();
    if (!o.at("--ortho").is_null()) c.orthoPath = o.at("--ortho").at("path").get<std::string>();
    c.tiling.tileSize = o.at("--tile-size").get<int64_t>();
    c.tiling.overlap = o.at("--overlap").get<int64_t>();
    c.tiling.sampling = o.at("--sampling").get<int64_t>();
    c.simplify = !o.at("--no-simplify").get<bool>();
    c.simplifyOptions.maxError = o.at("--max-error").get<double>();
    if (!o.at("--ratio").is_null()) c.simplifyOptions.ratio = o.at("--ratio").get<double>();
    c.simplifyOptions.colorWeight = o.at("--color-weight").get<double>();
    c.stitchOptions.epsilon = o.at("--stitch-epsilon").get<double>();
    c.jpegQuality = o.at("--jpeg-quality").get<int>();
    c.fillHoles = o.at("--fill-holes").get<int>();
    c.geo.crs = o.at("--crs").get<std::string>();
    c.geo.verticalCrs = o.at("--vertical-crs").get<std::string>();
    LANDMESH_RETURN_IF_ERROR(parseSimplifyMethod(o.at("--simplify-method").get<std::string>(), &c.simplifyOptions.method));
    LANDMESH_RETURN_IF_ERROR(parseFormats(o.at("--formats").get<std::string>(), &c.formats));
    LANDMESH_RETURN_IF_ERROR(parseGlbCompression(o.at("--glb-compression").get<std::string>(), &c.glb));
    // Keep the caller's run settings (threads, folder, quiet, command line).
    c.outDir = config->outDir;
    c.threads = config->threads;
    c.quiet = config->quiet;
    c.commandLine = config->commandLine;
    *config = std::move(c);
    return Status::ok();
  } catch (const std::exception& e) {
    return Status::badInput(recordPath + ": not a landmesh sharded-run record (" + e.what() + ")");
  }
}

Status ShardRun::open(RunContext* ctx, bool* complete) {
  *complete = false;
  outDir_ = ctx->outDir;
  plan_ = ctx->plan;
  LANDMESH_RETURN_IF_ERROR(makeShardPlan(ctx->plan, spec_.count, ctx->config.formats.tiles3d, &shards_));
  bool previousRun = false;
  LANDMESH_RETURN_IF_ERROR(checkOutputFolder(outDir_, ctx->config.force, &previousRun));
  if (previousRun && fs::exists(outDir_ / ".landmesh" / "run.json") && !fs::exists(shardedRunPath(outDir_)))
    return Status::badInput(what() + ": --out " + outDir_.string() +
                            " holds a one-machine run; shard into an empty folder (or remove that run first)");
  LANDMESH_RETURN_IF_ERROR(lockOutputFolder(outDir_, RunLock::Mode::kShared, what(), &folderLock_));
  paths_ = ShardPaths::of(outDir_, spec_.index);
  LANDMESH_RETURN_IF_ERROR(paths_.create());
  std::error_code ec;
  for (const fs::path& d : {outDir_ / "tiles", outDir_ / ".landmesh" / "preview"}) {
    fs::create_directories(d, ec);
    if (ec) return Status::runtime("--out " + outDir_.string() + ": cannot create " + d.string() + ": " + ec.message());
  }
  LANDMESH_RETURN_IF_ERROR(shardLock_.tryLock(paths_.lock, RunLock::Mode::kExclusive));
  if (!shardLock_.held())
    return Status::badInput(what() + ": shard " + std::to_string(spec_.index) + " is already running (" +
                            shardLock_.otherOwner().text() + ") into " + outDir_.string());
  LANDMESH_RETURN_IF_ERROR(recordShardedRun(outDir_, paths_.tmp, shardedRunRecord(*ctx, spec_.count), what()));
  ctx->tmpDir = paths_.tmp;
  scope_ = makeShardScope(ctx->plan, shards_, spec_.index);
  ShardState before;
  if (readShardState(paths_, &before).isOk() && before.phase == ShardState::Phase::kComplete &&
      before.count == spec_.count)
    *complete = true;
  return Status::ok();
}

Status ShardRun::markRunning() {
  state_ = ShardState();
  state_.index = spec_.index;
  state_.count = spec_.count;
  state_.phase = ShardState::Phase::kRunning;
  state_.host = hostName();
  state_.pid = static_cast<long>(::getpid());
  char ts[32];
  state_.started = timestampNow(ts);
  state_.tiles = scope_.ownTiles;
  cpuAtStart_ = processCpuSeconds();
  return writeShardState(paths_, state_);
}

Status ShardRun::close(const RunTotals& totals, const LodLevels& lod, double seconds, const Status& outcome) {
  char ts[32];
  state_.ended = timestampNow(ts);
  state_.seconds = seconds;
  state_.cpuSeconds = processCpuSeconds() - cpuAtStart_;
  state_.haloComputed = haloComputed_;
  state_.haloRead = haloRead_;
  state_.phase = outcome.isOk() ? ShardState::Phase::kComplete : ShardState::Phase::kFailed;
  state_.error = outcome.message();
  nlohmann::json report;
  totals.tilesJson(&report);
  state_.figures = {{"stage_thread_seconds", report["stage_thread_seconds"]}, {"tiles", report["tiles"]}};
  state_.parents.clear();
  for (std::size_t l = 0; l < lod.contexts.size(); ++l) {
    const int level = static_cast<int>(l) + 1;
    const TilePlan& p = lod.contexts[l]->plan;
    const int64_t f = int64_t{1} << level;  // leaves per parent side
    for (int64_t i = 0; i < p.tileCount(); ++i) {
      const TileKey k = p.keyOf(i);
      if (shards_.shardOf({k.row * f, k.col * f}) != spec_.index) continue;
      const TileResult& r = lod.results[l][static_cast<std::size_t>(i)];
      if (r.status.isOk() && !r.files.empty()) state_.parents.emplace_back(level, r);
    }
  }
  return writeShardState(paths_, state_);
}

ManifestLocation ShardRun::manifestLocation() const {
  return {paths_.folder, outDir_ / "tiles", paths_.tmp, outDir_.string() + " (shard " + spec_.text() + ")"};
}

bool ShardRun::seamParked(int64_t index) const {
  std::error_code ec;
  return fs::exists(paths_.seamFile(plan_.keyOf(index)), ec);
}

Status ShardRun::parkSeams(TileKey tile, const SeamSides& sides) const {
  std::string bytes;
  LANDMESH_RETURN_IF_ERROR(packSeamSides(tile, sides, &bytes));
  return writeFileAtomic(paths_.seamFile(tile), paths_.tmp, bytes);
}

bool ShardRun::readParkedSeams(TileKey halo, SeamSides* sides) {
  const fs::path file = ShardPaths::of(outDir_, shards_.shardOf(halo)).seamFile(halo);
  std::error_code ec;
  std::string bytes;
  TileKey key;
  if (!fs::exists(file, ec) || !readFile(file, &bytes).isOk() || !unpackSeamSides(bytes, &key, sides).isOk() ||
      !(key == halo))
    return false;
  ++haloRead_;
  return true;
}

Status ShardRun::parkPiece(const LodPiece& piece) const {
  std::string bytes;
  LANDMESH_RETURN_IF_ERROR(packLodPiece(piece, &bytes));
  return writeFileAtomic(paths_.pieceFile(piece.key), paths_.tmp, bytes);
}

}  // namespace landmesh
