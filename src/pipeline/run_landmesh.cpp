// The flow graph (the only file that includes oneTBB's flow_graph.h):
//
//   source -> limiter -> read -> mesh -> simplify -> cut --+--> seam merge -> write -> done
//                ^                                          |   (serial)   (parallel) (serial)
//                +------------ token back (port 1) ---------+      |
//                                                                  v  (3D Tiles only)
//            lod board 1 -> lod build 1 -> lod board 2 -> ... -> lod build top -> lod done
//              (serial)      (parallel)                                           (serial)
//
// The limiter bounds the tiles in the dense stages (read .. cut). A tile
// gives its token back as soon as its cut mesh is packed, before it waits
// for its neighbours in the seam-merge stage, so the graph cannot deadlock
// however many tiles a row has. Every message carries the tile's Status, so
// a failed tile flows to the end like any other. With 3D Tiles, every
// written tile hands its parent a piece (lod_parent.hpp); a level's board
// holds the pieces until a parent has all its children, and the parent is
// built, written and handed on to its own parent at once: levels of detail
// are made while the leaves stream, holding at most about one row of
// pieces per level. Data flows one way, from the source to the root.
//
// Each node's body is a named function of its own file (tile_stages,
// seam_stage, write_tile_job, lod_board, lod_levels); this file builds the
// nodes and their edges.
#include "landmesh/pipeline/run_landmesh.hpp"

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <unordered_map>

#include "guarded_stage.hpp"
#include "landmesh/io/atomic_file.hpp"
#include "landmesh/pipeline/lod_board.hpp"
#include "landmesh/pipeline/manifest.hpp"
#include "landmesh/pipeline/progress.hpp"
#include "landmesh/pipeline/ratio_pass.hpp"
#include "landmesh/pipeline/seam_board.hpp"
#include "landmesh/pipeline/tile_hashes.hpp"
#include "landmesh/pipeline/tile_stages.hpp"
#include "landmesh/pipeline/tiles_to_compute.hpp"
#include "lod_levels.hpp"
#include "output_folder.hpp"
#include "preview_stream.hpp"
#include "run_graph.hpp"
#include "run_report.hpp"
#include "scene_files.hpp"
#include "seam_stage.hpp"
#include "shard_run.hpp"
#include "update_run.hpp"
#include "write_tile_job.hpp"

namespace landmesh {
namespace flow = oneapi::tbb::flow;

namespace {

// What the leaf nodes' bodies share during one run.
struct LeafState {
  LeafState(const RunContext& c, const std::vector<int64_t>& compute, const std::map<int64_t, TileResult>& done,
            Manifest* m, RunTotals& t, Progress& p, PreviewStream* pv, bool lod, ShardRun* sh, const StoredSides* st)
      : ctx(c), toCompute(compute), finished(done), manifest(m), totals(t), progress(p), preview(pv), withLod(lod),
        shard(sh), stored(st) {}

  const RunContext& ctx;
  const std::vector<int64_t>& toCompute;                // in the order they are read
  const std::map<int64_t, TileResult>& finished;        // by an earlier run (--resume)
  Manifest* manifest;                                   // newly written tiles go here (when non-null)
  RunTotals& totals;
  Progress& progress;
  PreviewStream* preview;
  bool withLod;
  ShardRun* shard;  // null for a one-machine run
  const StoredSides* stored;  // --update: the neighbours whose stored seam sides stand in for them (else null)
  SeamBoard board{ctx.plan, ctx.config.stitchOptions};  // used by the serial seam node only
  std::unordered_map<int64_t, std::string> failedHalo;  // halo tiles that failed, why (serial seam node only)
  std::atomic<int64_t> nextTile{0};
  int64_t tilesOut = 0;  // tiles that left the graph (serial done node)
  oneapi::tbb::enumerable_thread_specific<std::unique_ptr<TileReader>> readers;

  // The calling thread's own reader (opened once per thread, never shared).
  TileReader* readerFor(TileResult& r) {
    std::unique_ptr<TileReader>& reader = readers.local();
    if (!reader) {
      const ReadPattern pattern{ctx.plan.C0 * ctx.frame.s, ctx.streamsByColumns()};
      Status s = TileReader::open(ctx.dsm, ctx.ortho ? &*ctx.ortho : nullptr, ctx.frame, &reader, pattern);
      if (!s.isOk()) {
        r.status = s.withContext("tile " + r.key.name());
        return nullptr;
      }
    }
    return reader.get();
  }

  // Whether tile `index` is written by this run (every tile of a one-machine
  // run; a shard's own tiles).
  bool owns(int64_t index) const { return !shard || shard->scope().owns(index); }

  // Finished tiles that no computed tile needs are counted as they are, and
  // their seams settled without them (as are other shards' tiles).
  void countTilesNotComputed() {
    std::vector<char> computed(static_cast<std::size_t>(ctx.plan.tileCount()), 0);
    for (int64_t i : toCompute) computed[static_cast<std::size_t>(i)] = 1;
    for (int64_t i = 0; i < ctx.plan.tileCount(); ++i) {
      if (computed[static_cast<std::size_t>(i)]) continue;
      board.markAbsent(ctx.plan.keyOf(i));
      if (!owns(i)) continue;
      totals.add(finished.at(i));
      if (preview) preview->tileDone(ctx.plan.keyOf(i));
      progress.tileDone(false);
    }
  }

  // The next tile to read, or stop (all read, or the run was asked to stop).
  int64_t nextToRead(oneapi::tbb::flow_control& fc) {
    if (ctx.config.stop && ctx.config.stop->load() != 0) {
      fc.stop();
      return 0;
    }
    const int64_t i = nextTile.fetch_add(1);
    if (i >= static_cast<int64_t>(toCompute.size())) {
      fc.stop();
      return 0;
    }
    return toCompute[static_cast<std::size_t>(i)];
  }

  DensePtr read(int64_t index) {
    auto tile = std::make_shared<DenseTile>();
    tile->result.key = ctx.plan.keyOf(index);
    // --update: a neighbour the round does not write gives its stored sides.
    if (stored && stored->sidesOnly(index) && stored->read(tile->result.key, &tile->seams)) {
      tile->seamsRead = true;
      return tile;
    }
    // A halo tile's seams, when its own shard has parked them.
    if (!owns(index) && shard->readParkedSeams(tile->result.key, &tile->seams)) {
      tile->seamsRead = true;
      return tile;
    }
    if (!owns(index)) shard->noteHaloComputed();
    guardedStage(tile->result, [&] {
      if (TileReader* reader = readerFor(tile->result)) readStage(ctx, *reader, *tile);
    });
    return tile;
  }

  void mesh(DenseTile& tile) {
    if (!tile.seamsRead) guardedStage(tile.result, [&] { meshStage(ctx, tile); });
  }
  void simplify(DenseTile& tile) {
    if (!tile.seamsRead) guardedStage(tile.result, [&] { simplifyStage(ctx, tile); });
  }

  // Cut and pack (its dense data released); an exception fails the tile. A
  // shard's own edge tile parks its seam sides for the neighbour shards.
  ParkedPtr cut(DensePtr tile) {
    ParkedPtr parked;
    if (tile->seamsRead) {
      parked = std::make_shared<ParkedTile>();
      parked->result = tile->result;
      parked->sides = std::move(tile->seams);
      parked->sidesOnly = true;
      const CutSides has = ctx.cutSides(parked->result.key);
      const bool present[4] = {has.west, has.east, has.north, has.south};
      for (int s = 0; s < 4; ++s)
        if (present[s]) parked->result.sideHashes[s] = seamSideHash(parked->sides[s]);
      return parked;
    }
    try {
      parked = cutStage(ctx, *tile);
    } catch (const std::exception& e) {
      parked = std::make_shared<ParkedTile>();
      parked->result = tile->result;
      parked->result.status = Status::runtime("tile " + tile->result.key.name() + ": " + e.what());
    }
    const int64_t index = ctx.plan.indexOf(parked->result.key);
    // A one-machine run keeps every tile's sides, for --update's neighbours.
    if (!shard && parked->result.status.isOk()) {
      const Status s = storeSeamSides(ctx, parked->result.key, parked->sides);
      if (!s.isOk()) parked->result.status = s.withContext("tile " + parked->result.key.name());
    }
    if (shard && owns(index) && shard->scope().isEdge(index) && parked->result.status.isOk()) {
      const Status s = shard->parkSeams(parked->result.key, parked->sides);
      if (!s.isOk()) parked->result.status = s.withContext("tile " + parked->result.key.name());
    }
    return parked;
  }

  // The seam-merge stage. A shard writes its own tiles only: another
  // shard's (halo) tile leaves here, and an own tile beside a halo tile that
  // failed fails too, rather than be written with an unstitched seam.
  std::vector<WritePtr> seam(ParkedPtr parked) {
    const int64_t index = ctx.plan.indexOf(parked->result.key);
    if (!owns(index) && !parked->result.status.isOk()) failedHalo[index] = parked->result.status.message();
    std::vector<WritePtr> jobs = seamStage(ctx, board, std::move(parked), totals);
    if (!shard) return jobs;
    std::vector<WritePtr> own;
    for (WritePtr& job : jobs) {
      TileResult& r = job->tile->result;
      if (!owns(ctx.plan.indexOf(r.key))) {  // a halo tile: its seams are merged, nothing else is needed
        std::error_code ec;
        if (!job->tile->spillPath.empty()) std::filesystem::remove(job->tile->spillPath, ec);
        continue;
      }
      const TileKey k = r.key;
      for (TileKey n : {TileKey{k.row, k.col - 1}, TileKey{k.row, k.col + 1}, TileKey{k.row - 1, k.col},
                        TileKey{k.row + 1, k.col}}) {
        if (n.row < 0 || n.col < 0 || n.row >= ctx.plan.Nh || n.col >= ctx.plan.Nw || !r.status.isOk()) continue;
        auto failed = failedHalo.find(ctx.plan.indexOf(n));
        if (failed != failedHalo.end())
          r.status = Status::runtime("tile " + k.name() + ": its neighbour in shard " +
                                     std::to_string(shard->shards().shardOf(n)) + " failed: " + failed->second);
      }
      own.push_back(std::move(job));
    }
    return own;
  }

  WrittenTile write(WriteJob& job) {
    if (job.tile->sidesOnly) {  // --update: a neighbour whose files stand as they are
      WrittenTile w;
      w.forParent.key = job.tile->result.key;
      w.result = std::make_shared<TileResult>(finished.at(ctx.plan.indexOf(job.tile->result.key)));
      return w;
    }
    WrittenTile w = writeTileJob(ctx, [this](TileResult& r) { return readerFor(r); }, job, finished, withLod);
    if (ctx.storeLodPieces) keepPiece(w);
    return w;
  }

  // One-machine 3D Tiles runs: a tile written now stores the piece it gives
  // its parent; one an earlier run finished already has (the same bytes).
  void keepPiece(WrittenTile& w) {
    const auto earlier = finished.find(ctx.plan.indexOf(w.forParent.key));
    if (earlier != finished.end()) {
      w.forParent.pieceHash = earlier->second.pieceHash;
      return;
    }
    if (!w.forParent.piece || !w.forParent.status.isOk() || !w.result->status.isOk()) return;
    uint64_t hash = 0;
    const Status s = storeLodPiece(ctx, 0, *w.forParent.piece, &hash);
    if (!s.isOk()) {
      w.result->status = s.withContext("tile " + w.result->key.name());
      w.forParent.status = w.result->status;
      w.forParent.piece.reset();
      return;
    }
    w.forParent.pieceHash = w.result->pieceHash = hash;
  }

  // A tile has left the graph: into the manifest (when newly written), the
  // totals, the preview and the progress; then the application's hook.
  void done(TileResult& result) {
    if (result.status.isOk() && !result.resumed) {
      Status s = manifest ? manifest->append(result) : Status::ok();
      if (!s.isOk()) result.status = s.withContext("tile " + result.key.name());
    }
    totals.add(result);
    if (preview) preview->tileDone(result.key);
    progress.tileDone(!result.status.isOk());
    ++tilesOut;
    if (ctx.config.afterTile) ctx.config.afterTile(tilesOut);
  }
};

// The leaves' nodes and edges (the first line of the picture above).
struct LeafNodes {
  using CutNode = flow::multifunction_node<DensePtr, std::tuple<ParkedPtr, long>>;
  using SeamNode = flow::multifunction_node<ParkedPtr, std::tuple<WritePtr>>;
  using WriteNode = flow::multifunction_node<WritePtr, std::tuple<ResultPtr, LodChild>>;

  LeafNodes(flow::graph& g, LeafState& s, std::size_t tokens)
      : source(g, [&s](oneapi::tbb::flow_control& fc) { return s.nextToRead(fc); }),
        limiter(g, tokens),
        read(g, flow::unlimited, [&s](int64_t index) { return s.read(index); }),
        mesh(g, flow::unlimited,
             [&s](DensePtr tile) {
               s.mesh(*tile);
               return tile;
             }),
        simplify(g, flow::unlimited,
                 [&s](DensePtr tile) {
                   s.simplify(*tile);
                   return tile;
                 }),
        cut(g, flow::unlimited,
            [&s](DensePtr tile, CutNode::output_ports_type& ports) {
              ParkedPtr parked = s.cut(std::move(tile));
              std::get<1>(ports).try_put(1);  // token back before waiting for neighbours
              std::get<0>(ports).try_put(std::move(parked));
            }),
        seam(g, flow::serial,
             [&s](ParkedPtr parked, SeamNode::output_ports_type& ports) {
               for (WritePtr& job : s.seam(std::move(parked))) std::get<0>(ports).try_put(std::move(job));
             }),
        write(g, flow::unlimited,
              [&s](WritePtr job, WriteNode::output_ports_type& ports) {
                WrittenTile w = s.write(*job);
                std::get<0>(ports).try_put(w.result);
                if (s.withLod) std::get<1>(ports).try_put(std::move(w.forParent));
              }),
        done(g, flow::serial, [&s](ResultPtr result) {
          s.done(*result);
          return flow::continue_msg();
        }) {
    flow::make_edge(source, limiter);
    flow::make_edge(limiter, read);
    flow::make_edge(read, mesh);
    flow::make_edge(mesh, simplify);
    flow::make_edge(simplify, cut);
    flow::make_edge(flow::output_port<1>(cut), limiter.decrementer());
    flow::make_edge(flow::output_port<0>(cut), seam);
    flow::make_edge(flow::output_port<0>(seam), write);
    flow::make_edge(flow::output_port<0>(write), done);
  }

  flow::input_node<int64_t> source;
  flow::limiter_node<int64_t, long> limiter;
  flow::function_node<int64_t, DensePtr> read;
  flow::function_node<DensePtr, DensePtr> mesh, simplify;
  CutNode cut;
  SeamNode seam;
  WriteNode write;
  flow::function_node<ResultPtr, flow::continue_msg> done;
};

}  // namespace

void keepParentPiece(const RunContext& ctx, const LodJob& job, TileResult& result, LodChild* next) {
  for (const LodChild& c : job.children)
    result.childPieces[static_cast<std::size_t>((c.key.row % 2) * 2 + c.key.col % 2)] = c.pieceHash;
  if (!next || !next->piece || !next->status.isOk() || !result.status.isOk()) return;
  uint64_t hash = 0;
  const Status s = storeLodPiece(ctx, ctx.level, *next->piece, &hash);
  if (!s.isOk()) {
    result.status = s.withContext("3D Tiles parent lod" + std::to_string(ctx.level) + "/" + job.key.name());
    next->status = result.status;
    next->piece.reset();
    return;
  }
  next->pieceHash = result.pieceHash = hash;
}

namespace {

// The parent levels' nodes: per level a board (serial) collects the
// children, a build node (parallel) makes the parent and passes its piece
// to the next level's board, a done node (serial) keeps its result.
class LodNodes {
 public:
  using BoardNode = flow::multifunction_node<LodChild, std::tuple<LodJobPtr>>;
  using BuildNode = flow::multifunction_node<LodJobPtr, std::tuple<ResultPtr, LodChild>>;
  using DoneNode = flow::function_node<ResultPtr, flow::continue_msg>;

  // With `topPieces` (a shard whose blocks are the top level built here),
  // the top level's pieces go there instead of stopping at the root.
  LodNodes(flow::graph& g, const RunContext& leaves, LodLevels& lod, flow::sender<LodChild>& leafPieces,
           flow::receiver<LodChild>* topPieces) {
    for (std::size_t l = 0; l < lod.contexts.size(); ++l) {
      const RunContext* parentCtx = lod.contexts[l].get();
      const TilePlan& childPlan = l == 0 ? leaves.plan : lod.contexts[l - 1]->plan;
      boardState_.push_back(std::make_unique<LodBoard>(childPlan, parentCtx->plan));
      addLevel(g, parentCtx, boardState_.back().get(), &lod.results[l], l + 1 == lod.contexts.size() && !topPieces,
               l < lod.manifests.size() ? lod.manifests[l].get() : nullptr);
      if (l == 0) flow::make_edge(leafPieces, *boards_[0]);
      else flow::make_edge(flow::output_port<1>(*builds_[l - 1]), *boards_[l]);
    }
    if (topPieces && lod.contexts.empty()) flow::make_edge(leafPieces, *topPieces);
    else if (topPieces) flow::make_edge(flow::output_port<1>(*builds_.back()), *topPieces);
  }

 private:
  void addLevel(flow::graph& g, const RunContext* parentCtx, LodBoard* board, std::vector<TileResult>* results,
                bool top, Manifest* records) {
    boards_.push_back(std::make_unique<BoardNode>(
        g, flow::serial, [board](LodChild child, BoardNode::output_ports_type& ports) {
          if (LodJobPtr job = board->add(std::move(child))) std::get<0>(ports).try_put(std::move(job));
        }));
    builds_.push_back(std::make_unique<BuildNode>(
        g, flow::unlimited, [parentCtx, top](LodJobPtr job, BuildNode::output_ports_type& ports) {
          LodChild next;
          next.key = job->key;
          ResultPtr result = buildParentTile(*parentCtx, *job, top ? nullptr : &next);
          if (parentCtx->storeLodPieces) keepParentPiece(*parentCtx, *job, *result, top ? nullptr : &next);
          job.reset();  // the children's pieces are freed here
          std::get<0>(ports).try_put(std::move(result));
          if (!top) std::get<1>(ports).try_put(std::move(next));
        }));
    dones_.push_back(std::make_unique<DoneNode>(g, flow::serial, [results, parentCtx, records](ResultPtr r) {
      if (records && r->status.isOk()) {
        const Status s = records->append(*r);
        if (!s.isOk()) r->status = s.withContext("3D Tiles parent lod" + std::to_string(parentCtx->level) + "/" + r->key.name());
      }
      (*results)[static_cast<std::size_t>(parentCtx->plan.indexOf(r->key))] = *r;
      return flow::continue_msg();
    }));
    flow::make_edge(*boards_.back(), *builds_.back());
    flow::make_edge(flow::output_port<0>(*builds_.back()), *dones_.back());
  }

  std::vector<std::unique_ptr<LodBoard>> boardState_;
  std::vector<std::unique_ptr<BoardNode>> boards_;
  std::vector<std::unique_ptr<BuildNode>> builds_;
  std::vector<std::unique_ptr<DoneNode>> dones_;
};

}  // namespace

void runGraph(const RunContext& ctx, const std::vector<int64_t>& toCompute, const std::map<int64_t, TileResult>& finished,
              Manifest* manifest, RunTotals& totals, Progress& progress, std::size_t tokens, LodLevels* lod,
              PreviewStream* preview, ShardRun* shard, bool parkPieces, const StoredSides* stored) {
  // (--update gives no parent levels but stores the leaves' pieces.)
  const bool withLod = (lod && !lod->contexts.empty()) || parkPieces || (stored && ctx.storeLodPieces);
  LeafState state(ctx, toCompute, finished, manifest, totals, progress, preview, withLod, shard, stored);
  state.countTilesNotComputed();
  flow::graph g;
  LeafNodes leaves(g, state, tokens);
  flow::function_node<LodChild, flow::continue_msg> park(g, flow::unlimited, [&](LodChild piece) {
    if (piece.status.isOk() && piece.piece) {
      const Status s = shard->parkPiece(*piece.piece);
      if (!s.isOk()) totals.fatal(s.withContext("3D Tiles piece " + piece.key.name()));
    }
    return flow::continue_msg();
  });
  std::optional<LodNodes> parents;
  if (withLod && lod) parents.emplace(g, ctx, *lod, flow::output_port<1>(leaves.write), parkPieces ? &park : nullptr);
  leaves.source.activate();
  g.wait_for_all();
}

Status planJson(const std::string& dsmPath, const TilingParams& tiling, int shards, bool levelsOfDetail,
                nlohmann::json* out) {
  RasterInfo dsm;
  LANDMESH_RETURN_IF_ERROR(inspectRaster(dsmPath, "--dsm", &dsm));
  LANDMESH_RETURN_IF_ERROR(validateInputs(dsm, nullptr));
  TilePlan plan;
  LANDMESH_RETURN_IF_ERROR(makeTilePlan(dsm.width, dsm.height, tiling, &plan));
  *out = planToJson(plan);
  (*out)["dsm"] = inputToJson(dsm);
  if (shards > 0) {
    ShardPlan sp;
    const Status s = makeShardPlan(plan, shards, levelsOfDetail, &sp);
    if (!s.isOk()) return Status::badInput("--shards " + std::to_string(shards) + ": " + s.message().substr(s.message().find(": ") + 2));
    nlohmann::json list = nlohmann::json::array();
    for (int k = 0; k < shards; ++k)
      list.push_back({{"tiles", sp.shardTiles[static_cast<std::size_t>(k)]}, {"halo", sp.shardHalo[static_cast<std::size_t>(k)]},
                      {"blocks", sp.blocksOf(k).size()}});
    (*out)["shards"] = {{"count", shards},
                        {"block_level", sp.blockLevel},
                        {"block_tiles", sp.blockSize},
                        {"lod_top_level", sp.lodTopLevel},
                        {"levels_of_detail", levelsOfDetail},
                        {"per_shard", list}};
  }
  return Status::ok();
}

namespace {

// Shard config.shard of a sharded run: its own tiles, their seams with the
// neighbour shards, its blocks' levels of detail (shard_run.hpp).
Status runShard(const RunConfig& config, RunOutcome* outcome) {
  const auto start = std::chrono::steady_clock::now();
  RunContext ctx;
  LANDMESH_RETURN_IF_ERROR(makeRunContext(config, &ctx));
  noteAssumedHeights(ctx);
  auto stopped = [&] { return config.stop && config.stop->load() != 0; };
  if (stopped()) {  // before the folder is touched
    outcome->interrupted = true;
    outcome->tilesTotal = ctx.plan.tileCount();
    return Status::ok();
  }
  ShardRun shard(*config.shard);
  bool complete = false;
  LANDMESH_RETURN_IF_ERROR(shard.open(&ctx, &complete));
  if (complete) {
    outcome->summary = "shard " + shard.spec().text() + " is already complete; nothing to do";
    return Status::ok();
  }
  configureBlockCache();
  Manifest manifest;
  std::map<int64_t, TileResult> finished;
  const nlohmann::json fingerprint = runFingerprint(ctx);
  LANDMESH_RETURN_IF_ERROR(config.resume ? manifest.resume(shard.manifestLocation(), fingerprint, ctx.plan, &finished)
                                         : manifest.create(shard.manifestLocation(), fingerprint));
  LANDMESH_RETURN_IF_ERROR(shard.markRunning());
  const std::vector<int64_t> toCompute =
      shardTilesToCompute(ctx.plan, shard.scope(), finished, config.formats.tiles3d, ctx.streamsByColumns(),
                          [&](int64_t i) { return shard.seamParked(i); });

  const int threads = config.threads > 0 ? config.threads : oneapi::tbb::info::default_concurrency();
  oneapi::tbb::global_control parallelism(oneapi::tbb::global_control::max_allowed_parallelism,
                                          static_cast<std::size_t>(threads));
  const std::size_t tokens = static_cast<std::size_t>(config.denseTiles > 0 ? config.denseTiles : 2 * threads);
  // --ratio: the budget is the whole raster's, as in a one-machine run.
  if (sharesRatioBudget(config)) shareRatioBudget(&ctx);
  // The levels of detail inside the shard's blocks (1 .. m); finish builds
  // the ones above from the pieces of the blocks' roots.
  LodLevels lod;
  const int blockLevel = shard.shards().blockLevel;
  if (config.formats.tiles3d) {
    LANDMESH_RETURN_IF_ERROR(makeLodLevels(ctx, &lod));
    lod.contexts.resize(static_cast<std::size_t>(blockLevel));
    lod.results.resize(static_cast<std::size_t>(blockLevel));
  }
  const bool parkPieces = config.formats.tiles3d && blockLevel < shard.shards().lodTopLevel;

  RunTotals totals(ctx.plan);
  Progress progress(shard.scope().ownTiles, config.quiet);
  runGraph(ctx, toCompute, finished, &manifest, totals, progress, tokens, &lod, nullptr, &shard, parkPieces);
  progress.finish();
  if (stopped() && totals.done() != shard.scope().ownTiles) {
    // Its finished tiles are in its manifest; state.json still says
    // "running", which finish reports as stopped, and --resume completes it.
    outcome->interrupted = true;
    outcome->tilesDone = totals.done() - totals.failed();
    outcome->tilesTotal = shard.scope().ownTiles;
    return Status::ok();
  }
  if (totals.done() != shard.scope().ownTiles && totals.fatalStatus().isOk())
    totals.fatal(Status::runtime("internal error: " + std::to_string(totals.done()) + " of " +
                                 std::to_string(shard.scope().ownTiles) + " tiles of the shard left the graph"));
  // Every parent of the shard's blocks must have been built.
  for (std::size_t l = 0; l < lod.contexts.size() && totals.failureStatus().isOk(); ++l) {
    const TilePlan& p = lod.contexts[l]->plan;
    const int64_t f = int64_t{1} << (l + 1);
    for (int64_t i = 0; i < p.tileCount(); ++i) {
      const TileKey k = p.keyOf(i);
      if (shard.shards().shardOf({k.row * f, k.col * f}) != shard.spec().index) continue;
      const TileResult& r = lod.results[l][static_cast<std::size_t>(i)];
      if (!r.status.isOk()) totals.fatal(r.status.withContext("3D Tiles level " + std::to_string(l + 1)));
      else if (r.files.empty())
        totals.fatal(Status::runtime("internal error: 3D Tiles parent lod" + std::to_string(l + 1) + "/" + k.name() +
                                     " was not built"));
    }
  }
  const Status result = !totals.fatalStatus().isOk() ? totals.fatalStatus() : totals.failureStatus();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Status closed = shard.close(totals, lod, seconds, result);
  nlohmann::json figures;
  totals.tilesJson(&figures);
  char line[256];
  std::snprintf(line, sizeof line, "%lld of %lld tiles (%zu failed), %lld triangles, max error %.3f m, %.2f s",
                static_cast<long long>(shard.scope().ownTiles), static_cast<long long>(ctx.plan.tileCount()),
                figures["tiles"]["failed"].size(), static_cast<long long>(figures["triangles_out"].get<int64_t>()),
                figures["max_error"].get<double>(), seconds);
  outcome->summary = "shard " + shard.spec().text() + ": " + line;
  return !result.isOk() ? result : closed;
}

}  // namespace

Status runLandmesh(const RunConfig& config, RunOutcome* outcome) {
  if (config.shard) return runShard(config, outcome);
  if (config.update) return runUpdate(config, outcome);
  const auto start = std::chrono::steady_clock::now();
  RunContext ctx;
  LANDMESH_RETURN_IF_ERROR(makeRunContext(config, &ctx));
  noteAssumedHeights(ctx);
  ctx.storeLodPieces = config.formats.tiles3d && ctx.plan.tileCount() > 1;  // for a later --update
  auto stopped = [&] { return config.stop && config.stop->load() != 0; };
  if (stopped()) {  // before the folder is touched
    outcome->interrupted = true;
    outcome->tilesTotal = ctx.plan.tileCount();
    return Status::ok();
  }
  RunLock folderLock;  // held until the run ends
  LANDMESH_RETURN_IF_ERROR(prepareOutputFolder(ctx.outDir, config.force, config.resume, &folderLock));
  configureBlockCache();

  // Tiles an earlier run finished (--resume), and the tiles to compute.
  Manifest manifest;
  std::map<int64_t, TileResult> finished;
  const nlohmann::json fingerprint = runFingerprint(ctx);
  LANDMESH_RETURN_IF_ERROR(config.resume ? manifest.resume(ctx.outDir, fingerprint, ctx.plan, &finished)
                                         : manifest.create(ctx.outDir, fingerprint));
  LANDMESH_RETURN_IF_ERROR(writeInputGrids(ctx));  // for a later --update
  // The inputs' stored blocks, kept once every tile is made from them.
  forgetInputBlocks(ctx.outDir);
  InputBlocks blocks;
  hashInputBlocks(ctx, &blocks);
  const std::vector<int64_t> toCompute =
      tilesToCompute(ctx.plan, finished, config.formats.tiles3d, ctx.streamsByColumns());

  const int threads = config.threads > 0 ? config.threads : oneapi::tbb::info::default_concurrency();
  oneapi::tbb::global_control parallelism(oneapi::tbb::global_control::max_allowed_parallelism,
                                          static_cast<std::size_t>(threads));
  const std::size_t tokens = static_cast<std::size_t>(config.denseTiles > 0 ? config.denseTiles : 2 * threads);
  if (sharesRatioBudget(config)) shareRatioBudget(&ctx);
  LodLevels lod;
  if (config.formats.tiles3d) LANDMESH_RETURN_IF_ERROR(makeLodLevels(ctx, &lod));
  if (ctx.storeLodPieces) LANDMESH_RETURN_IF_ERROR(createLodRecords(ctx, fingerprint, &lod));

  const int64_t tileCount = ctx.plan.tileCount();
  RunTotals totals(ctx.plan);
  Progress progress(tileCount, config.quiet);
  PreviewStream preview(ctx);
  runGraph(ctx, toCompute, finished, &manifest, totals, progress, tokens, &lod, &preview);
  progress.finish();
  if (stopped() && totals.done() != tileCount) {
    // The tiles written are complete and in the manifest; the rest, and
    // every file that describes the whole run, are left to --resume.
    outcome->interrupted = true;
    outcome->tilesDone = totals.done() - totals.failed();
    outcome->tilesTotal = tileCount;
    return Status::ok();
  }
  if (totals.done() != tileCount && totals.fatalStatus().isOk()) {
    totals.fatal(Status::runtime("internal error: " + std::to_string(totals.done()) + " of " +
                                 std::to_string(tileCount) + " tiles left the graph"));
  }
  const std::vector<std::vector<TileResult>> levels = writeSceneFiles(ctx, lod, totals, preview);
  if (totals.fatalStatus().isOk() && totals.failureStatus().isOk()) {
    const Status s = writeInputBlocks(ctx, blocks);
    if (!s.isOk()) totals.fatal(s);
  }

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome->report = buildReport(ctx, totals, threads, tokens, seconds);
  if (config.formats.tiles3d) outcome->report["lod_levels"] = lodLevelsJson(lod, levels);
  const Status reportStatus = writeFileAtomic(ctx.outDir / "report.json", ctx.tmpDir, outcome->report.dump(2) + "\n");
  outcome->summary = summaryLine(ctx, totals, seconds);
  if (!totals.fatalStatus().isOk()) return totals.fatalStatus();
  if (!reportStatus.isOk()) return reportStatus;
  return totals.failureStatus();
}

}  // namespace landmesh
