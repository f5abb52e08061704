// landmesh run --update: the checks, the hashing pass, the rounds of
// recomputed tiles, and the scene files and report of the updated folder.
#include "update_run.hpp"

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <mutex>

#include "landmesh/io/atomic_file.hpp"
#include "landmesh/pipeline/manifest.hpp"
#include "landmesh/pipeline/ratio_pass.hpp"
#include "landmesh/pipeline/shard_folder.hpp"
#include "landmesh/pipeline/tile_hashes.hpp"
#include "landmesh/pipeline/tiles_to_compute.hpp"
#include "landmesh/pipeline/update_plan.hpp"
#include "output_folder.hpp"
#include "run_graph.hpp"
#include "scene_files.hpp"

namespace landmesh {
namespace fs = std::filesystem;

fs::path seamImagePath(const fs::path& outDir, TileKey key) {
  return outDir / ".landmesh" / "seams" / (key.name() + ".seam");
}

Status storeSeamSides(const RunContext& ctx, TileKey key, const SeamSides& sides) {
  std::string image;
  LANDMESH_RETURN_IF_ERROR(packSeamSides(key, sides, &image));
  return writeFileAtomic(seamImagePath(ctx.outDir, key), ctx.tmpDir, image);
}

fs::path pieceImagePath(const fs::path& outDir, int level, TileKey key) {
  return outDir / ".landmesh" / "pieces" / std::to_string(level) / (key.name() + ".piece");
}

Status storeLodPiece(const RunContext& ctx, int level, const LodPiece& piece, uint64_t* hash) {
  std::string image;
  LANDMESH_RETURN_IF_ERROR(packLodPiece(piece, &image));
  *hash = checksum64(image);
  const fs::path path = pieceImagePath(ctx.outDir, level, piece.key);
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) return Status::runtime("cannot create " + path.parent_path().string() + ": " + ec.message());
  return writeFileAtomic(path, ctx.tmpDir, image);
}

ManifestLocation lodRecordsLocation(const fs::path& outDir, int level) {
  const std::string l = std::to_string(level);
  return {outDir / ".landmesh" / "lod" / l, outDir / "tiles" / ("lod" + l), outDir / ".landmesh" / "tmp",
          outDir.string() + " (3D Tiles level " + l + ")"};
}

Status createLodRecords(const RunContext& ctx, const nlohmann::json& fingerprint, LodLevels* lod) {
  lod->manifests.clear();
  for (std::size_t l = 0; l < lod->contexts.size(); ++l) {
    const ManifestLocation where = lodRecordsLocation(ctx.outDir, static_cast<int>(l + 1));
    std::error_code ec;
    fs::create_directories(where.folder, ec);
    if (ec) return Status::runtime("cannot create " + where.folder.string() + ": " + ec.message());
    lod->manifests.push_back(std::make_unique<Manifest>());
    LANDMESH_RETURN_IF_ERROR(lod->manifests.back()->create(where, fingerprint));
  }
  return Status::ok();
}

nlohmann::json inputGrids(const RunContext& ctx) {
  auto grid = [](const RasterInfo& r) -> nlohmann::json {
    return {{"width", r.width}, {"height", r.height}, {"geotransform", r.geotransform},
            {"crs", r.crsName}, {"crs_wkt", r.crsWkt}};
  };
  return {{"dsm", grid(ctx.dsm)}, {"ortho", ctx.ortho ? grid(*ctx.ortho) : nlohmann::json(nullptr)}};
}

Status writeInputGrids(const RunContext& ctx) {
  return writeFileAtomic(ctx.outDir / ".landmesh" / "grids.json", ctx.tmpDir, inputGrids(ctx).dump(2) + "\n");
}

namespace {

nlohmann::json blocksJson(const StoredBlocks& b) {
  if (!b.usable()) return nullptr;
  nlohmann::json hashes = nlohmann::json::array();
  for (uint64_t h : b.hashes) hashes.push_back(std::to_string(h));
  return {{"layout", b.layout}, {"width", b.width}, {"height", b.height}, {"block", {b.blockWidth, b.blockHeight}},
          {"hashes", hashes}};
}

StoredBlocks blocksFromJson(const nlohmann::json& j) {
  StoredBlocks b;
  try {
    if (!j.is_object()) return b;
    b.width = j.at("width").get<int64_t>();
    b.height = j.at("height").get<int64_t>();
    b.blockWidth = j.at("block").at(0).get<int64_t>();
    b.blockHeight = j.at("block").at(1).get<int64_t>();
    for (const auto& h : j.at("hashes")) b.hashes.push_back(std::stoull(h.get<std::string>()));
    b.layout = j.at("layout").get<std::string>();
  } catch (const std::exception&) {
    return StoredBlocks();
  }
  return b.usable() ? b : StoredBlocks();
}

fs::path blocksPath(const fs::path& outDir) { return outDir / ".landmesh" / "blocks.json"; }

// The blocks can tell which tiles changed: both usable, on one layout and grid.
bool comparable(const StoredBlocks& a, const StoredBlocks& b) {
  return a.usable() && b.usable() && a.layout == b.layout && a.width == b.width && a.height == b.height &&
         a.blockWidth == b.blockWidth && a.blockHeight == b.blockHeight;
}

}  // namespace

void hashInputBlocks(const RunContext& ctx, InputBlocks* out) {
  *out = InputBlocks();
  if (!hashStoredBlocks(ctx.dsm.path, "--dsm", 1, &out->dsm).isOk()) out->dsm = StoredBlocks();
  if (ctx.ortho && !hashStoredBlocks(ctx.ortho->path, "--ortho", 3, &out->ortho).isOk()) out->ortho = StoredBlocks();
}

Status writeInputBlocks(const RunContext& ctx, const InputBlocks& blocks) {
  const nlohmann::json j = {{"dsm", blocksJson(blocks.dsm)}, {"ortho", blocksJson(blocks.ortho)}};
  return writeFileAtomic(blocksPath(ctx.outDir), ctx.tmpDir, j.dump() + "\n");
}

void forgetInputBlocks(const fs::path& outDir) {
  std::error_code ec;
  fs::remove(blocksPath(outDir), ec);
}

InputBlocks readInputBlocks(const fs::path& outDir) {
  InputBlocks b;
  std::string text;
  if (!readFile(blocksPath(outDir), &text).isOk()) return b;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return b;
  b.dsm = blocksFromJson(j.value("dsm", nlohmann::json()));
  b.ortho = blocksFromJson(j.value("ortho", nlohmann::json()));
  return b;
}

std::vector<char> tilesToHash(const RunContext& ctx, const InputBlocks& before, const InputBlocks& now,
                              const std::map<int64_t, TileResult>& records) {
  const int64_t n = ctx.plan.tileCount();
  const bool tells = comparable(before.dsm, now.dsm) && (!ctx.ortho || comparable(before.ortho, now.ortho));
  std::vector<char> out(static_cast<std::size_t>(n), 1);
  if (!tells) return out;
  const std::vector<PixelRect> dsm = changedBlockRects(before.dsm, now.dsm);
  const std::vector<PixelRect> ortho = ctx.ortho ? changedBlockRects(before.ortho, now.ortho) : std::vector<PixelRect>();
  for (int64_t i = 0; i < n; ++i) {
    if (!records.count(i)) continue;  // computed anyway
    const TileFootprint f = tileReadFootprint(ctx, ctx.plan.keyOf(i));
    out[static_cast<std::size_t>(i)] = touchesAny(f.dsm, dsm) || (ctx.ortho && touchesAny(f.ortho, ortho));
  }
  return out;
}

bool StoredSides::read(TileKey key, SeamSides* sides) const {
  const auto record = records_.find(ctx_.plan.indexOf(key));
  if (record == records_.end()) return false;
  std::string image;
  if (!readFile(seamImagePath(ctx_.outDir, key), &image).isOk()) return false;
  TileKey stored;
  if (!unpackSeamSides(image, &stored, sides).isOk() || !(stored == key)) return false;
  const CutSides has = ctx_.cutSides(key);
  const bool present[4] = {has.west, has.east, has.north, has.south};
  for (int s = 0; s < 4; ++s)
    if (present[s] && seamSideHash((*sides)[static_cast<std::size_t>(s)]) != record->second.sideHashes[static_cast<std::size_t>(s)])
      return false;
  return true;
}

namespace {

const char* kFullRun = "a full run is needed (run without --update)";

// What a fingerprint key is called on the command line.
std::string optionWords(const std::string& key) {
  if (key == "tiling") return "--tile-size, --overlap or --sampling";
  if (key == "simplify") return "simplification options (--max-error, --ratio, --color-weight, --simplify-method, --no-simplify)";
  if (key == "ortho") return "--ortho (one run has an orthophoto, the other none)";
  std::string words = "--" + key;
  for (char& c : words) c = c == '_' ? '-' : c;
  return words;
}

// The folder's run against this one: the same version and every option that
// changes bytes (the inputs may be other files, on the same grids).
Status compareFingerprints(const fs::path& dir, const nlohmann::json& before, const nlohmann::json& now) {
  const std::string folder = "--update: " + dir.string();
  if (!before.is_object()) return Status::badInput(folder + ": its .landmesh/run.json is damaged; " + kFullRun);
  if (before.value("version", std::string()) != now.value("version", std::string()))
    return Status::badInput(folder + " was made by landmesh " + before.value("version", std::string("?")) +
                            ", this is landmesh " + now.value("version", std::string("?")) + ", whose tiles differ; " +
                            kFullRun);
  std::vector<std::string> keys;
  for (const auto& [key, value] : now.items()) keys.push_back(key);
  for (const auto& [key, value] : before.items())
    if (!now.contains(key)) keys.push_back(key);
  for (const std::string& key : keys) {
    if (key == "version") continue;
    const nlohmann::json a = before.contains(key) ? before[key] : nlohmann::json(nullptr);
    const nlohmann::json b = now.contains(key) ? now[key] : nlohmann::json(nullptr);
    // Inputs are compared by their content (the tiles' hashes), not their
    // names, sizes or times; only having an orthophoto or not counts here.
    const bool same = key == "dsm" || key == "ortho" ? a.is_null() == b.is_null() : a == b;
    if (!same) return Status::badInput(folder + " was made with other " + optionWords(key) + "; " + kFullRun);
  }
  return Status::ok();
}

Status compareGrids(const nlohmann::json& before, const nlohmann::json& now) {
  for (const char* which : {"dsm", "ortho"}) {
    const std::string name = std::string(which) == "dsm" ? "the DSM" : "the orthophoto";
    const nlohmann::json& a = before.contains(which) ? before[which] : nlohmann::json(nullptr);
    const nlohmann::json& b = now[which];
    if (a.is_null() || b.is_null()) continue;  // (having one or not is an option, compared before)
    if (a.value("width", int64_t{0}) != b.value("width", int64_t{0}) ||
        a.value("height", int64_t{0}) != b.value("height", int64_t{0}))
      return Status::badInput("--update: " + name + "'s size changed (" + std::to_string(a.value("width", int64_t{0})) +
                              " x " + std::to_string(a.value("height", int64_t{0})) + " pixels, now " +
                              std::to_string(b.value("width", int64_t{0})) + " x " +
                              std::to_string(b.value("height", int64_t{0})) + "); " + kFullRun);
    if (a.value("crs_wkt", std::string()) != b.value("crs_wkt", std::string())) {
      auto crs = [](const nlohmann::json& g) {
        const std::string n = g.value("crs", std::string());
        return n.empty() ? std::string("none") : n;
      };
      return Status::badInput("--update: " + name + "'s CRS changed (" + crs(a) + ", now " + crs(b) + "); " + kFullRun);
    }
    if (a.value("geotransform", nlohmann::json()) != b.value("geotransform", nlohmann::json()))
      return Status::badInput("--update: " + name + "'s georeferencing changed (origin or pixel size); " +
                              std::string(kFullRun));
  }
  return Status::ok();
}

// Reads a JSON file of the folder's bookkeeping; null when absent or damaged.
nlohmann::json readJson(const fs::path& path) {
  std::string text;
  if (!readFile(path, &text).isOk()) return nullptr;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

// Checks that `dir` holds a one-machine run this update can bring up to
// date, and takes its lock. Reads only until the lock is taken.
Status openUpdatableFolder(const RunContext& ctx, const nlohmann::json& fingerprint, RunLock* lock) {
  const fs::path& dir = ctx.outDir;
  std::error_code ec;
  if (!fs::exists(dir / ".landmesh" / "run.json", ec))
    return Status::badInput("--update: " + dir.string() + " holds no landmesh run to update (run once without --update)");
  if (fs::exists(shardedRunPath(dir), ec))
    return Status::badInput("--update: " + dir.string() +
                            " holds a sharded run; --update takes the folder of a one-machine run");
  LANDMESH_RETURN_IF_ERROR(lockOutputFolder(dir, RunLock::Mode::kExclusive, "--out " + dir.string(), lock));
  LANDMESH_RETURN_IF_ERROR(compareFingerprints(dir, readJson(dir / ".landmesh" / "run.json"), fingerprint));
  const nlohmann::json grids = readJson(dir / ".landmesh" / "grids.json");
  if (grids.is_null() || (ctx.storeLodPieces && !fs::exists(lodRecordsLocation(dir, 1).folder / "manifest.jsonl", ec)))
    return Status::badInput("--update: " + dir.string() +
                            " was made by a landmesh that kept no input grids, hashes or 3D Tiles pieces; run once "
                            "without --update");
  return compareGrids(grids, inputGrids(ctx));
}

// The hashes of the tiles' inputs as they are now: read in parallel for
// the tiles `hash` names, the recorded ones for the others (whose inputs
// cannot have changed).
Status hashTiles(const RunContext& ctx, const std::vector<char>& hash, const std::map<int64_t, TileResult>& records,
                 std::vector<uint64_t>* hashes) {
  const int64_t n = ctx.plan.tileCount();
  hashes->assign(static_cast<std::size_t>(n), 0);
  std::vector<int64_t> todo;
  for (int64_t i = 0; i < n; ++i) {
    if (hash[static_cast<std::size_t>(i)]) todo.push_back(i);
    else (*hashes)[static_cast<std::size_t>(i)] = records.at(i).inputHash;
  }
  oneapi::tbb::enumerable_thread_specific<std::unique_ptr<TileReader>> readers;
  std::mutex mutex;
  Status failure;
  oneapi::tbb::parallel_for(std::size_t{0}, todo.size(), [&](std::size_t t) {
    if (ctx.config.stop && ctx.config.stop->load() != 0) return;
    const int64_t i = todo[t];
    const TileKey key = ctx.plan.keyOf(i);
    Status s;
    try {
      std::unique_ptr<TileReader>& reader = readers.local();
      if (!reader) s = TileReader::open(ctx.dsm, ctx.ortho ? &*ctx.ortho : nullptr, ctx.frame, &reader);
      if (s.isOk()) s = tileInputHash(ctx, *reader, key, &(*hashes)[static_cast<std::size_t>(i)]);
    } catch (const std::exception& e) {
      s = Status::runtime(e.what());
    }
    if (!s.isOk()) {
      std::lock_guard guard(mutex);
      if (failure.isOk()) failure = s.message().rfind("tile ", 0) == 0 ? s : s.withContext("tile " + key.name());
    }
  });
  return failure;
}

std::vector<TileHashes> hashesOf(const TilePlan& plan, const std::map<int64_t, TileResult>& records) {
  std::vector<TileHashes> out(static_cast<std::size_t>(plan.tileCount()));
  for (const auto& [index, r] : records) {
    TileHashes& h = out[static_cast<std::size_t>(index)];
    h.present = r.status.isOk() && r.hashesKnown;
    h.inputs = r.inputHash;
    h.sides = r.sideHashes;
    h.stitched = r.stitchedWith;
  }
  return out;
}

// What the update did, for report.json and the summary line.
struct UpdateLog {
  nlohmann::json tiles = nlohmann::json::array();
  int64_t inputs = 0, seam = 0, missing = 0, parent = 0, hashed = 0;
  int64_t filesWritten = 0, filesKept = 0;
  int rounds = 0;
  double hashSeconds = 0;

  void note(const TilePlan& plan, int64_t index, const TileUpdate& u, int round) {
    nlohmann::json t = {{"tile", plan.keyOf(index).name()}, {"reason", updateReasonName(u.reason)}, {"round", round}};
    if (u.reason == UpdateReason::kSeam) t["of"] = u.seamOf.name();
    tiles.push_back(std::move(t));
    (u.reason == UpdateReason::kInputs ? inputs : u.reason == UpdateReason::kSeam ? seam : missing) += 1;
  }
  nlohmann::json toJson() const {
    return {{"rounds", rounds},
            {"tiles_hashed", hashed},
            {"hash_seconds", hashSeconds},
            {"recomputed", {{"inputs", inputs}, {"seam", seam}, {"missing", missing}, {"parent", parent}}},
            {"files_rewritten", filesWritten},
            {"files_unchanged", filesKept},
            {"tiles", tiles}};
  }
};

// Rebuilds the 3D Tiles parents whose children's pieces are not the ones
// they were built from, level by level from the leaves (`leaves`: the
// leaves' records as they stand), loading the children's pieces from the
// folder; records and stores what it builds. Fills lod->results.
Status updateParents(const RunContext& ctx, const std::map<int64_t, TileResult>& leaves, LodLevels* lod,
                     UpdateLog* log) {
  std::vector<uint64_t> below(static_cast<std::size_t>(ctx.plan.tileCount()), 0);  // pieces of the level below
  for (const auto& [index, r] : leaves) below[static_cast<std::size_t>(index)] = r.pieceHash;
  for (std::size_t l = 0; l < lod->contexts.size(); ++l) {
    const RunContext& pc = *lod->contexts[l];
    const int level = static_cast<int>(l + 1);
    const bool top = l + 1 == lod->contexts.size();
    const TilePlan& childPlan = l == 0 ? ctx.plan : lod->contexts[l - 1]->plan;
    lod->manifests.push_back(std::make_unique<Manifest>());
    Manifest& records = *lod->manifests.back();
    std::map<int64_t, TileResult> built;
    LANDMESH_RETURN_IF_ERROR(records.openForUpdate(lodRecordsLocation(ctx.outDir, level), pc.plan, &built));
    auto childrenOf = [&](TileKey p) {
      std::vector<TileKey> c;
      for (int64_t r = 2 * p.row; r < std::min(2 * p.row + 2, childPlan.Nh); ++r)
        for (int64_t col = 2 * p.col; col < std::min(2 * p.col + 2, childPlan.Nw); ++col) c.push_back({r, col});
      return c;
    };
    std::vector<int64_t> stale;
    for (int64_t i = 0; i < pc.plan.tileCount(); ++i) {
      auto it = built.find(i);
      bool upToDate = it != built.end() && it->second.hashesKnown;
      for (TileKey c : childrenOf(pc.plan.keyOf(i)))
        upToDate = upToDate && it->second.childPieces[static_cast<std::size_t>((c.row % 2) * 2 + c.col % 2)] ==
                                   below[static_cast<std::size_t>(childPlan.indexOf(c))];
      if (!upToDate) stale.push_back(i);
    }
    std::vector<ResultPtr> results(stale.size());
    oneapi::tbb::parallel_for(std::size_t{0}, stale.size(), [&](std::size_t s) {
      const TileKey key = pc.plan.keyOf(stale[s]);
      LodJob job;
      job.key = key;
      Status failure;
      for (TileKey c : childrenOf(key)) {
        LodChild child;
        child.key = c;
        child.pieceHash = below[static_cast<std::size_t>(childPlan.indexOf(c))];
        std::string image;
        auto piece = std::make_shared<LodPiece>();
        Status st = readFile(pieceImagePath(ctx.outDir, level - 1, c), &image);
        if (st.isOk() && checksum64(image) != child.pieceHash)
          st = Status::runtime(pieceImagePath(ctx.outDir, level - 1, c).string() +
                               ": not the piece its tile recorded (run without --update)");
        if (st.isOk()) st = unpackLodPiece(image, piece.get());
        child.status = st;
        if (st.isOk()) child.piece = std::move(piece);
        job.children.push_back(std::move(child));
      }
      LodChild next;
      next.key = key;
      ResultPtr result = buildParentTile(pc, job, top ? nullptr : &next);
      keepParentPiece(pc, job, *result, top ? nullptr : &next);
      if (result->status.isOk()) {
        const Status st = records.append(*result);
        if (!st.isOk()) result->status = st.withContext("3D Tiles parent lod" + std::to_string(level) + "/" + key.name());
      }
      results[s] = std::move(result);
    });
    Status failed;
    for (std::size_t s = 0; s < stale.size(); ++s) {
      const ResultPtr& r = results[s];
      log->tiles.push_back({{"tile", "lod" + std::to_string(level) + "/" + r->key.name()}, {"reason", "parent"}});
      ++log->parent;
      log->filesWritten += r->filesWritten;
      log->filesKept += static_cast<int64_t>(r->files.size()) - r->filesWritten;
      if (!r->status.isOk() && failed.isOk()) failed = r->status;
      built[stale[s]] = *r;
    }
    if (!failed.isOk()) return failed;
    below.assign(static_cast<std::size_t>(pc.plan.tileCount()), 0);
    for (auto& [index, r] : built) {
      below[static_cast<std::size_t>(index)] = r.pieceHash;
      lod->results[l][static_cast<std::size_t>(index)] = r;
    }
    if (ctx.config.stop && ctx.config.stop->load() != 0) return Status::ok();
  }
  return Status::ok();
}

// The rounds most updates need: the changed tiles, then their seam
// neighbours, then a check that nothing is left. More means sides that do
// not follow from their inputs, which is a bug.
constexpr int kMaxRounds = 4;

}  // namespace

Status runUpdate(const RunConfig& config, RunOutcome* outcome) {
  const auto start = std::chrono::steady_clock::now();
  RunContext ctx;
  LANDMESH_RETURN_IF_ERROR(makeRunContext(config, &ctx));
  ctx.keepUnchangedFiles = true;
  ctx.storeLodPieces = config.formats.tiles3d && ctx.plan.tileCount() > 1;
  auto stopped = [&] { return config.stop && config.stop->load() != 0; };
  if (stopped()) {
    outcome->interrupted = true;
    outcome->tilesTotal = ctx.plan.tileCount();
    return Status::ok();
  }
  const nlohmann::json fingerprint = runFingerprint(ctx);
  RunLock folderLock;  // held until the update ends
  LANDMESH_RETURN_IF_ERROR(openUpdatableFolder(ctx, fingerprint, &folderLock));
  Manifest manifest;
  std::map<int64_t, TileResult> records;
  LANDMESH_RETURN_IF_ERROR(manifest.openForUpdate(ManifestLocation::ofRun(ctx.outDir), ctx.plan, &records));
  for (const auto& [index, r] : records)
    if (!r.hashesKnown)
      return Status::badInput("--update: " + ctx.outDir.string() +
                              " was made by a landmesh that kept no input hashes; run once without --update");
  // Which tiles' inputs may have changed, from the inputs' stored blocks.
  const auto hashStart = std::chrono::steady_clock::now();
  InputBlocks blocksNow;
  hashInputBlocks(ctx, &blocksNow);
  const std::vector<char> toHash = tilesToHash(ctx, readInputBlocks(ctx.outDir), blocksNow, records);
  // From here the folder is being changed: without report.json it no longer
  // looks finished until the update is complete, and without blocks.json
  // the next update hashes every tile (some are made from other inputs).
  std::error_code ec;
  forgetInputBlocks(ctx.outDir);
  fs::remove(ctx.outDir / "report.json", ec);
  fs::remove_all(ctx.tmpDir, ec);
  for (const char* sub : {"tmp", "preview", "seams"}) fs::create_directories(ctx.outDir / ".landmesh" / sub, ec);
  fs::create_directories(ctx.tilesDir, ec);
  if (ec) return Status::runtime("--out " + ctx.outDir.string() + ": cannot create folder: " + ec.message());
  configureBlockCache();

  const int threads = config.threads > 0 ? config.threads : oneapi::tbb::info::default_concurrency();
  oneapi::tbb::global_control parallelism(oneapi::tbb::global_control::max_allowed_parallelism,
                                          static_cast<std::size_t>(threads));
  const std::size_t tokens = static_cast<std::size_t>(config.denseTiles > 0 ? config.denseTiles : 2 * threads);
  const int64_t tileCount = ctx.plan.tileCount();

  UpdateLog log;
  std::vector<uint64_t> inputsNow;
  // --ratio: every tile's share of the budget may move, whichever blocks
  // changed: the budget again, and every tile hashed with its share.
  std::vector<char> hashNow = toHash;
  if (sharesRatioBudget(config)) {
    shareRatioBudget(&ctx);
    std::fill(hashNow.begin(), hashNow.end(), char{1});
  }
  LANDMESH_RETURN_IF_ERROR(hashTiles(ctx, hashNow, records, &inputsNow));
  log.hashSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - hashStart).count();
  for (char h : hashNow) log.hashed += h;

  // Rounds: the tiles not up to date, written again; their neighbours stand
  // in with their stored sides.
  RunTotals roundFailures(ctx.plan);
  Status failed;
  while (!stopped() && failed.isOk()) {
    const std::vector<TileUpdate> out = tilesOutOfDate(ctx.plan, hashesOf(ctx.plan, records), inputsNow);
    std::map<int64_t, TileResult> finished = records;
    int64_t count = 0;
    for (int64_t i = 0; i < tileCount; ++i) {
      if (out[static_cast<std::size_t>(i)].reason == UpdateReason::kUpToDate) continue;
      log.note(ctx.plan, i, out[static_cast<std::size_t>(i)], log.rounds + 1);
      finished.erase(i);
      ++count;
    }
    if (count == 0) break;
    if (++log.rounds > kMaxRounds) {
      failed = Status::runtime("--update: the seams of " + std::to_string(count) +
                               " tiles still change after " + std::to_string(kMaxRounds) + " rounds");
      break;
    }
    const std::vector<int64_t> toCompute = tilesToCompute(ctx.plan, finished, false, ctx.streamsByColumns());
    std::vector<char> sidesOnly(static_cast<std::size_t>(tileCount), 0);
    for (int64_t i : toCompute) sidesOnly[static_cast<std::size_t>(i)] = finished.count(i) ? 1 : 0;
    const StoredSides stored(ctx, sidesOnly, records);
    RunTotals totals(ctx.plan);
    Progress progress(tileCount, config.quiet);
    runGraph(ctx, toCompute, finished, &manifest, totals, progress, tokens, nullptr, nullptr, nullptr, false, &stored);
    progress.finish();
    if (!totals.fatalStatus().isOk()) failed = totals.fatalStatus();
    const std::vector<TileResult> results = totals.results();
    for (int64_t i = 0; i < tileCount; ++i) {
      if (finished.count(i) || !totals.present(i)) continue;  // not this round's, or dropped by a stop
      const TileResult& r = results[static_cast<std::size_t>(i)];
      if (!r.status.isOk()) {
        roundFailures.add(r);
        if (failed.isOk()) failed = totals.failureStatus();
        records.erase(i);
        continue;
      }
      records[i] = r;
      records[i].resumed = true;  // in the manifest now; a later round takes it as it is
      log.filesWritten += r.filesWritten;
      log.filesKept += static_cast<int64_t>(r.files.size()) - r.filesWritten;
    }
  }
  if (stopped()) {
    outcome->interrupted = true;
    outcome->tilesTotal = tileCount;
    int64_t upToDate = 0;
    const std::vector<TileUpdate> out = tilesOutOfDate(ctx.plan, hashesOf(ctx.plan, records), inputsNow);
    for (const TileUpdate& u : out) upToDate += u.reason == UpdateReason::kUpToDate;
    outcome->tilesDone = upToDate;
    return Status::ok();
  }

  // The folder's tiles as they stand now, for the scene files and the report.
  RunTotals totals(ctx.plan);
  for (const auto& [index, r] : records) totals.add(r);
  for (const TileResult& r : roundFailures.results())
    if (!r.status.isOk() && !records.count(ctx.plan.indexOf(r.key))) totals.add(r);
  if (!failed.isOk() && totals.failureStatus().isOk()) totals.fatal(failed);
  LodLevels lod;
  if (config.formats.tiles3d && totals.fatalStatus().isOk() && totals.failureStatus().isOk()) {
    Status s = makeLodLevels(ctx, &lod);
    if (s.isOk() && ctx.storeLodPieces) s = updateParents(ctx, records, &lod, &log);
    if (!s.isOk()) totals.fatal(s);
  }
  if (stopped()) {  // while the parents were rebuilt
    outcome->interrupted = true;
    outcome->tilesTotal = outcome->tilesDone = tileCount;
    return Status::ok();
  }
  PreviewStream preview(ctx);
  for (int64_t i = 0; i < tileCount; ++i) preview.tileDone(ctx.plan.keyOf(i));
  const std::vector<std::vector<TileResult>> levels = writeSceneFiles(ctx, lod, totals, preview);
  const bool complete = totals.fatalStatus().isOk() && totals.failureStatus().isOk();
  // The folder now describes these inputs: a later --resume or --update
  // compares with them.
  if (complete) {
    Status s = writeFileAtomic(ctx.outDir / ".landmesh" / "run.json", ctx.tmpDir, fingerprint.dump(2) + "\n");
    if (s.isOk()) s = writeInputGrids(ctx);
    if (s.isOk()) s = writeInputBlocks(ctx, blocksNow);
    if (!s.isOk()) totals.fatal(s);
  }

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome->report = buildReport(ctx, totals, threads, tokens, seconds);
  if (config.formats.tiles3d) outcome->report["lod_levels"] = lodLevelsJson(lod, levels);
  outcome->report["update"] = log.toJson();
  const Status reportStatus = writeFileAtomic(ctx.outDir / "report.json", ctx.tmpDir, outcome->report.dump(2) + "\n");
  char line[256];
  std::snprintf(line, sizeof line,
                "update: %lld of %lld tiles recomputed (%lld inputs, %lld seams) in %d rounds, %lld files rewritten, "
                "%lld kept; hashing %.2f s; %.2f s",
                static_cast<long long>(log.inputs + log.seam + log.missing), static_cast<long long>(tileCount),
                static_cast<long long>(log.inputs), static_cast<long long>(log.seam), log.rounds,
                static_cast<long long>(log.filesWritten), static_cast<long long>(log.filesKept), log.hashSeconds,
                seconds);
  outcome->summary = line;
  if (!totals.fatalStatus().isOk()) return totals.fatalStatus();
  if (!reportStatus.isOk()) return reportStatus;
  return totals.failureStatus();
}

}  // namespace landmesh
