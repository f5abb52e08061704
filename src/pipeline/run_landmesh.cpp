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
// pieces per level.
#include "landmesh/pipeline/run_landmesh.hpp"

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "landmesh/io/atomic_file.hpp"
#include "landmesh/io/tile_formats.hpp"
#include "landmesh/io/tileset_writer.hpp"
#include "landmesh/io/viewer_page.hpp"
#include "landmesh/pipeline/manifest.hpp"
#include "landmesh/pipeline/seam_board.hpp"
#include "output_folder.hpp"
#include "landmesh/pipeline/progress.hpp"
#include "run_report.hpp"
#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {
namespace flow = oneapi::tbb::flow;

namespace {

// Runs one stage body, turning an escaping exception (allocation failure)
// into the tile's status instead of cancelling the graph.
template <class F>
void guarded(TileResult& r, F&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    r.status = Status::runtime(std::string("tile ") + r.key.name() + ": " + e.what());
  }
}

Status prepareContext(const RunConfig& config, RunContext* ctx) {
  ctx->config = config;
  LANDMESH_RETURN_IF_ERROR(inspectRaster(config.dsmPath, "--dsm", &ctx->dsm));
  if (!config.orthoPath.empty()) {
    RasterInfo ortho;
    LANDMESH_RETURN_IF_ERROR(inspectRaster(config.orthoPath, "--ortho", &ortho));
    ctx->ortho = ortho;
  }
  LANDMESH_RETURN_IF_ERROR(validateInputs(ctx->dsm, ctx->ortho ? &*ctx->ortho : nullptr));
  LANDMESH_RETURN_IF_ERROR(makeTilePlan(ctx->dsm.width, ctx->dsm.height, config.tiling, &ctx->plan));
  ctx->frame = makeRasterFrame(ctx->dsm, config.tiling.sampling);
  ctx->origin[0] = ctx->dsm.west();
  ctx->origin[1] = ctx->dsm.south();
  ctx->origin[2] = 0.0;
  ctx->outDir = config.outDir;
  ctx->tilesDir = ctx->outDir / "tiles";
  ctx->tmpDir = ctx->outDir / ".landmesh" / "tmp";
  ctx->preview = PreviewGrid::fit(ctx->frame.widthMetres(), ctx->frame.heightMetres(),
                                  ctx->frame.pixelW * static_cast<double>(config.tiling.sampling));
  return Status::ok();
}

// preview.png while the tiles are made: the picture's rows are encoded a
// band at a time, a tile row's band as soon as that row and every row north
// of it are done (their patches composed, black where a tile has none), so
// the encoding runs beside the tiles still in the graph instead of alone
// after the last one (a 2048 x 2048 preview: 0.22 s). Rows are fed in order
// to one encoder, so the file is the same whatever the finish order, the
// thread count or a resume. The encoded bytes go band by band (memory: one
// band) to an AtomicFileWriter, committed as preview.png when the run is
// complete, its temporary file removed otherwise. Called from one thread at
// a time (the graph's serial done node, and before and after the graph).
class PreviewStream {
 public:
  explicit PreviewStream(const RunContext& ctx)
      : ctx_(ctx), done_(static_cast<std::size_t>(ctx.plan.Nh), 0), file_(ctx.outDir / "preview.png", ctx.tmpDir) {
    status_ = encoder_.begin(ctx.preview.width, ctx.preview.height);
  }
  void tileDone(TileKey k) {
    if (k.row < 0 || k.row >= ctx_.plan.Nh) return;
    ++done_[static_cast<std::size_t>(k.row)];
    while (nextTileRow_ < ctx_.plan.Nh && done_[static_cast<std::size_t>(nextTileRow_)] == ctx_.plan.Nw)
      emitTileRow(nextTileRow_++);
  }
  // The remaining rows (black below the last tile row's band), and
  // preview.png committed.
  Status finish() {
    while (nextTileRow_ < ctx_.plan.Nh) emitTileRow(nextTileRow_++);
    emitBlackUpTo(ctx_.preview.height);
    if (status_.isOk()) status_ = encoder_.finish(&bytes_);
    if (status_.isOk()) status_ = file_.append(bytes_);
    if (status_.isOk()) status_ = file_.commit();
    return status_;
  }

 private:
  void addRows(int count) {
    if (status_.isOk()) status_ = encoder_.addRows(band_.data(), count);
    encoder_.takeBytes(&bytes_);
    if (status_.isOk()) status_ = file_.append(bytes_);
  }
  void emitBlackUpTo(int row) {
    if (row <= nextPixelRow_ || !status_.isOk()) return;
    band_.assign(static_cast<std::size_t>(row - nextPixelRow_) * ctx_.preview.width * 3, 0);
    addRows(row - nextPixelRow_);
    nextPixelRow_ = row;
  }
  void emitTileRow(int64_t tileRow) {
    const PreviewGrid& g = ctx_.preview;
    const Rect core = ctx_.coreGround({tileRow, 0});
    const auto [first, end] = previewRows(g, core.ymin, core.ymax);
    emitBlackUpTo(first);
    if (end <= nextPixelRow_ || !status_.isOk()) return;
    const int y0 = nextPixelRow_;
    band_.assign(static_cast<std::size_t>(end - y0) * g.width * 3, 0);
    std::string bytes;
    for (int64_t col = 0; col < ctx_.plan.Nw; ++col) {
      const auto path = ctx_.outDir / ".landmesh" / "preview" / (TileKey{tileRow, col}.name() + ".patch");
      PreviewPatch p;
      if (!std::filesystem::exists(path) || !readFile(path, &bytes).isOk() || !decodePatch(bytes, &p)) continue;
      for (int j = 0; j < p.h; ++j) {
        const int row = p.y0 + j;
        if (row < y0 || row >= end || p.x0 + p.w > g.width) continue;
        std::memcpy(band_.data() + (static_cast<std::size_t>(row - y0) * g.width + p.x0) * 3,
                    p.rgb.data() + static_cast<std::size_t>(j) * p.w * 3, static_cast<std::size_t>(p.w) * 3);
      }
    }
    addRows(end - y0);
    nextPixelRow_ = end;
  }

  const RunContext& ctx_;
  std::vector<int64_t> done_;  // per tile row: tiles done
  int64_t nextTileRow_ = 0;
  int nextPixelRow_ = 0;
  std::vector<uint8_t> band_;
  std::string bytes_;
  PngRowEncoder encoder_;
  AtomicFileWriter file_;
  Status status_;
};

// The context of 3D Tiles parent level L: tiles 2^L times larger in ground
// extent, sampled 2^L times coarser (so each has as many sampled pixels as a
// leaf), the error bound 2^L times larger, glb output under tiles/lodL.
// A parent's core is exactly the union of its 2 x 2 children's cores.
Status makeLevelContext(const RunContext& base, int level, RunContext* out) {
  *out = base;
  out->level = level;
  const int64_t f = int64_t{1} << level;
  out->config.tiling.sampling = base.config.tiling.sampling * f;
  out->config.tiling.tileSize = base.plan.Cs * out->config.tiling.sampling;
  out->config.simplifyOptions.maxError = base.config.simplifyOptions.maxError * static_cast<double>(f);
  out->config.formats = OutputFormats{false, false, true, false};
  LANDMESH_RETURN_IF_ERROR(makeTilePlan(base.dsm.width, base.dsm.height, out->config.tiling, &out->plan));
  out->frame = makeRasterFrame(base.dsm, out->config.tiling.sampling);
  out->tilesDir = base.tilesDir / ("lod" + std::to_string(level));
  std::error_code ec;
  std::filesystem::create_directories(out->tilesDir, ec);
  if (ec) return Status::runtime("cannot create " + out->tilesDir.string() + ": " + ec.message());
  return Status::ok();
}

// tileset.json over the leaves (level 0) and the parent levels. A tile
// without triangles (all nodata) has no content there, and a tile with
// neither content nor children is left out, so that viewers fetch nothing
// empty (its .glb is still written); the root stays.
Status writeTileset(const RunContext& ctx, const std::vector<const RunContext*>& levelCtx,
                    const std::vector<std::vector<TileResult>>& levels) {
  std::vector<TilesetNode> nodes;
  std::vector<std::vector<int>> nodeOf(levels.size());
  for (std::size_t L = 0; L < levels.size(); ++L) {
    const RunContext& lc = *levelCtx[L];
    nodeOf[L].assign(levels[L].size(), -1);
    const bool rootLevel = L + 1 == levels.size();
    for (std::size_t i = 0; i < levels[L].size(); ++i) {
      const TileResult& r = levels[L][i];
      if (!r.status.isOk() || r.files.empty()) continue;
      const TileKey k = lc.plan.keyOf(static_cast<int64_t>(i));
      TilesetNode n;
      const bool hasContent = r.trianglesOut > 0;
      if (hasContent) n.uri = "tiles/" + (L == 0 ? std::string() : "lod" + std::to_string(L) + "/") + k.name() + ".glb";
      n.ground = lc.coreGround(k);
      n.zmin = hasContent ? r.zmin : std::numeric_limits<double>::infinity();
      n.zmax = hasContent ? r.zmax : -std::numeric_limits<double>::infinity();
      n.geometricError = L == 0 || !hasContent ? 0.0 : r.error.max;
      if (L > 0) {
        for (int64_t dr = 0; dr < 2; ++dr)
          for (int64_t dc = 0; dc < 2; ++dc) {
            const TileKey c{2 * k.row + dr, 2 * k.col + dc};
            const RunContext& cc = *levelCtx[L - 1];
            if (c.row >= cc.plan.Nh || c.col >= cc.plan.Nw) continue;
            const int child = nodeOf[L - 1][static_cast<std::size_t>(cc.plan.indexOf(c))];
            if (child < 0) continue;
            n.children.push_back(child);
            // A parent is never more exact than what it replaces.
            n.geometricError = std::max(n.geometricError, nodes[static_cast<std::size_t>(child)].geometricError);
            n.zmin = std::min(n.zmin, nodes[static_cast<std::size_t>(child)].zmin);
            n.zmax = std::max(n.zmax, nodes[static_cast<std::size_t>(child)].zmax);
          }
      }
      if (!hasContent && n.children.empty() && !rootLevel) continue;
      if (!(n.zmin <= n.zmax)) n.zmin = n.zmax = 0;  // an empty root
      nodeOf[L][i] = static_cast<int>(nodes.size());
      nodes.push_back(std::move(n));
    }
  }
  if (nodes.empty() || nodeOf.back().empty() || nodeOf.back()[0] < 0)
    return Status::runtime("tileset.json: the root tile was not built");
  std::array<double, 16> transform;
  LANDMESH_RETURN_IF_ERROR(localToEcefTransform(ctx.dsm, &transform));
  return writeFileAtomic(ctx.outDir / "tileset.json", ctx.tmpDir, formatTileset(nodes, nodeOf.back()[0], transform));
}

}  // namespace

Status planJson(const std::string& dsmPath, const TilingParams& tiling, nlohmann::json* out) {
  RasterInfo dsm;
  LANDMESH_RETURN_IF_ERROR(inspectRaster(dsmPath, "--dsm", &dsm));
  LANDMESH_RETURN_IF_ERROR(validateInputs(dsm, nullptr));
  TilePlan plan;
  LANDMESH_RETURN_IF_ERROR(makeTilePlan(dsm.width, dsm.height, tiling, &plan));
  *out = planToJson(plan);
  (*out)["dsm"] = inputToJson(dsm);
  return Status::ok();
}

// The 3D Tiles parent levels 1..top (contexts) and their tiles' results.
struct LodLevels {
  std::vector<std::unique_ptr<RunContext>> contexts;  // [L - 1] is level L
  std::vector<std::vector<TileResult>> results;       // [L - 1] by tile index of level L
};

// Streams the tiles `toCompute` (in the order they are to be read) through
// the flow graph. Tiles in `finished`
// (an earlier run's) that are computed only for their seams or their
// parent are not written again; finished tiles not in `toCompute` are
// counted as they are. Newly written tiles go to `manifest` (when
// non-null). With `lod`, the parent levels are built in the same graph
// (every tile must then be in `toCompute`).
static void runGraph(const RunContext& ctx, const std::vector<int64_t>& toCompute, const std::map<int64_t, TileResult>& finished,
              Manifest* manifest, RunTotals& totals, Progress& progress, std::size_t tokens, LodLevels* lod,
              PreviewStream* preview) {
  const RunConfig& config = ctx.config;
  const int64_t tileCount = ctx.plan.tileCount();
  int64_t tilesOut = 0;
  SeamBoard board(ctx.plan, config.stitchOptions);
  {
    std::vector<char> computed(static_cast<std::size_t>(tileCount), 0);
    for (int64_t i : toCompute) computed[static_cast<std::size_t>(i)] = 1;
    for (int64_t i = 0; i < tileCount; ++i) {
      if (computed[static_cast<std::size_t>(i)]) continue;
      board.markAbsent(ctx.plan.keyOf(i));
      totals.add(finished.at(i));
      if (preview) preview->tileDone(ctx.plan.keyOf(i));
      progress.tileDone(false);
    }
  }
  std::atomic<int64_t> nextTile{0};
  oneapi::tbb::enumerable_thread_specific<std::unique_ptr<TileReader>> readers;
  // The calling thread's own reader (opened once per thread, never shared).
  auto readerFor = [&](TileResult& r) -> TileReader* {
    std::unique_ptr<TileReader>& reader = readers.local();
    if (!reader) {
      Status s = TileReader::open(ctx.dsm, ctx.ortho ? &*ctx.ortho : nullptr, ctx.frame, &reader);
      if (!s.isOk()) {
        r.status = s.withContext("tile " + r.key.name());
        return nullptr;
      }
    }
    return reader.get();
  };

  flow::graph g;
  flow::input_node<int64_t> source(g, [&](oneapi::tbb::flow_control& fc) -> int64_t {
    const int64_t i = nextTile.fetch_add(1);
    if (i >= static_cast<int64_t>(toCompute.size())) {
      fc.stop();
      return 0;
    }
    return toCompute[static_cast<std::size_t>(i)];
  });
  flow::limiter_node<int64_t, long> limiter(g, tokens);
  flow::function_node<int64_t, DensePtr> read(g, flow::unlimited, [&](int64_t index) {
    auto tile = std::make_shared<DenseTile>();
    tile->result.key = ctx.plan.keyOf(index);
    guarded(tile->result, [&] {
      if (TileReader* reader = readerFor(tile->result)) readStage(ctx, *reader, *tile);
    });
    return tile;
  });
  flow::function_node<DensePtr, DensePtr> mesh(g, flow::unlimited, [&](DensePtr tile) {
    guarded(tile->result, [&] { meshStage(ctx, *tile); });
    return tile;
  });
  flow::function_node<DensePtr, DensePtr> simplify(g, flow::unlimited, [&](DensePtr tile) {
    guarded(tile->result, [&] { simplifyStage(ctx, *tile); });
    return tile;
  });
  using CutNode = flow::multifunction_node<DensePtr, std::tuple<ParkedPtr, long>>;
  CutNode cut(g, flow::unlimited, [&](DensePtr tile, CutNode::output_ports_type& ports) {
    ParkedPtr parked;
    try {
      parked = cutStage(ctx, *tile);
    } catch (const std::exception& e) {
      parked = std::make_shared<ParkedTile>();
      parked->result = tile->result;
      parked->result.status = Status::runtime("tile " + tile->result.key.name() + ": " + e.what());
    }
    tile.reset();
    std::get<1>(ports).try_put(1);  // token back before waiting for neighbours
    std::get<0>(ports).try_put(std::move(parked));
  });
  using SeamNode = flow::multifunction_node<ParkedPtr, std::tuple<WritePtr>>;
  SeamNode seam(g, flow::serial, [&](ParkedPtr parked, SeamNode::output_ports_type& ports) {
    std::vector<WritePtr> ready;
    try {
      ready = board.add(std::move(parked));
    } catch (const std::exception& e) {
      totals.fatal(Status::runtime(std::string("seam merge: ") + e.what()));
    }
    // Keep the waiting tiles' packed bytes under the budget: spill the ones
    // that will wait longest to temporary files.
    std::size_t held = 0;
    board.forEachHeldNewestFirst([&](ParkedTile& t) { held += t.heldBytes(); });
    const std::size_t budget = static_cast<std::size_t>(config.parkMb) << 20;
    board.forEachHeldNewestFirst([&](ParkedTile& t) {
      if (held <= budget || t.heldBytes() == 0) return;
      const std::size_t bytes = t.heldBytes();
      Status s = t.spill((ctx.tmpDir / ("spill_" + t.result.key.name() + ".bin")).string());
      if (!s.isOk()) {
        t.result.status = s.withContext("tile " + t.result.key.name());
        return;
      }
      held -= bytes;
      totals.noteSpilled();
    });
    totals.noteWaiting(board.waiting(), held);
    for (WritePtr& job : ready) std::get<0>(ports).try_put(std::move(job));
  });
  const bool withLod = lod && !lod->contexts.empty();
  using WriteNode = flow::multifunction_node<WritePtr, std::tuple<ResultPtr, LodChild>>;
  WriteNode write(g, flow::unlimited, [&](WritePtr job, WriteNode::output_ports_type& ports) {
    ResultPtr result;
    TileResult scratch = job->tile->result;
    LodChild child;
    child.key = scratch.key;
    guarded(scratch, [&] {
      TileReader* reader = ctx.ortho ? readerFor(scratch) : nullptr;
      if (!scratch.status.isOk()) {
        result = std::make_shared<TileResult>(scratch);
        return;
      }
      auto done = finished.find(ctx.plan.indexOf(scratch.key));
      if (done != finished.end()) {  // finished earlier: only its seams or its parent's piece were needed
        if (withLod) writeStage(ctx, reader, *job, &child, false);
        result = std::make_shared<TileResult>(done->second);
        return;
      }
      result = writeStage(ctx, reader, *job, withLod ? &child : nullptr);
    });
    if (!result) result = std::make_shared<TileResult>(scratch);
    if (withLod && !child.piece && child.status.isOk()) {
      child.status = !result->status.isOk()    ? result->status
                     : !scratch.status.isOk() ? scratch.status
                                              : Status::runtime("tile " + scratch.key.name() + ": no mesh for its parent");
    }
    std::get<0>(ports).try_put(result);
    if (withLod) std::get<1>(ports).try_put(std::move(child));
  });
  flow::function_node<ResultPtr, flow::continue_msg> done(g, flow::serial, [&](ResultPtr result) {
    if (result->status.isOk() && !result->resumed) {
      Status s = manifest ? manifest->append(*result) : Status::ok();
      if (!s.isOk()) result->status = s.withContext("tile " + result->key.name());
    }
    totals.add(*result);
    if (preview) preview->tileDone(result->key);
    progress.tileDone(!result->status.isOk());
    ++tilesOut;
    if (config.afterTile) config.afterTile(tilesOut);
    return flow::continue_msg();
  });

  flow::make_edge(source, limiter);
  flow::make_edge(limiter, read);
  flow::make_edge(read, mesh);
  flow::make_edge(mesh, simplify);
  flow::make_edge(simplify, cut);
  flow::make_edge(flow::output_port<1>(cut), limiter.decrementer());
  flow::make_edge(flow::output_port<0>(cut), seam);
  flow::make_edge(flow::output_port<0>(seam), write);
  flow::make_edge(flow::output_port<0>(write), done);

  // Parent levels: a board per level collects the children, a build node
  // makes the parent and passes its piece to the next level's board.
  using BoardNode = flow::multifunction_node<LodChild, std::tuple<LodJobPtr>>;
  using BuildNode = flow::multifunction_node<LodJobPtr, std::tuple<ResultPtr, LodChild>>;
  std::vector<std::unique_ptr<BoardNode>> boards;
  std::vector<std::unique_ptr<BuildNode>> builds;
  std::vector<std::map<int64_t, LodJobPtr>> waiting(withLod ? lod->contexts.size() : 0);
  std::vector<std::unique_ptr<flow::function_node<ResultPtr, flow::continue_msg>>> lodDone;
  for (std::size_t l = 0; withLod && l < lod->contexts.size(); ++l) {
    // (The nodes outlive this loop: they hold pointers, not references to its locals.)
    const RunContext* parentCtx = lod->contexts[l].get();
    const TilePlan* childPlan = l == 0 ? &ctx.plan : &lod->contexts[l - 1]->plan;
    std::map<int64_t, LodJobPtr>* board = &waiting[l];
    boards.push_back(std::make_unique<BoardNode>(g, flow::serial, [board, parentCtx, childPlan](LodChild child, BoardNode::output_ports_type& ports) {
      const TileKey pk{child.key.row / 2, child.key.col / 2};
      LodJobPtr& job = (*board)[parentCtx->plan.indexOf(pk)];
      if (!job) job = std::make_shared<LodJob>(), job->key = pk;
      job->children.push_back(std::move(child));
      std::size_t expected = 0;
      for (int64_t r = 2 * pk.row; r < std::min(2 * pk.row + 2, childPlan->Nh); ++r)
        for (int64_t c = 2 * pk.col; c < std::min(2 * pk.col + 2, childPlan->Nw); ++c) ++expected;
      if (job->children.size() < expected) return;
      LodJobPtr ready = std::move(job);
      board->erase(parentCtx->plan.indexOf(pk));
      std::get<0>(ports).try_put(std::move(ready));
    }));
    const bool top = l + 1 == lod->contexts.size();
    builds.push_back(std::make_unique<BuildNode>(g, flow::unlimited, [parentCtx, top](LodJobPtr job, BuildNode::output_ports_type& ports) {
      LodChild next;
      next.key = job->key;
      ResultPtr result;
      try {
        result = lodStage(*parentCtx, *job, top ? nullptr : &next);
      } catch (const std::exception& e) {
        result = std::make_shared<TileResult>();
        result->key = job->key;
        result->status = Status::runtime("3D Tiles parent lod" + std::to_string(parentCtx->level) + "/" +
                                         job->key.name() + ": " + e.what());
        next.piece.reset();
        next.status = result->status;
      }
      job.reset();  // the children's pieces are freed here
      std::get<0>(ports).try_put(std::move(result));
      if (!top) std::get<1>(ports).try_put(std::move(next));
    }));
    std::vector<TileResult>* slot = &lod->results[l];
    lodDone.push_back(std::make_unique<flow::function_node<ResultPtr, flow::continue_msg>>(
        g, flow::serial, [slot, parentCtx](ResultPtr r) {
          (*slot)[static_cast<std::size_t>(parentCtx->plan.indexOf(r->key))] = *r;
          return flow::continue_msg();
        }));
    flow::make_edge(*boards[l], *builds[l]);
    flow::make_edge(flow::output_port<0>(*builds[l]), *lodDone[l]);
    if (l == 0) flow::make_edge(flow::output_port<1>(write), *boards[0]);
    else flow::make_edge(flow::output_port<1>(*builds[l - 1]), *boards[l]);
  }
  source.activate();
  g.wait_for_all();
}

Status runLandmesh(const RunConfig& config, RunOutcome* outcome) {
  const auto start = std::chrono::steady_clock::now();
  RunContext ctx;
  LANDMESH_RETURN_IF_ERROR(prepareContext(config, &ctx));
  LANDMESH_RETURN_IF_ERROR(prepareOutputFolder(ctx.outDir, config.force, config.resume));
  configureBlockCache();

  // Tiles an earlier run finished (--resume), and the tiles to compute: the
  // unfinished ones and their finished neighbours, whose seams they need.
  Manifest manifest;
  std::map<int64_t, TileResult> finished;
  const nlohmann::json fingerprint = runFingerprint(ctx);
  LANDMESH_RETURN_IF_ERROR(config.resume ? manifest.resume(ctx.outDir, fingerprint, ctx.plan, &finished)
                                         : manifest.create(ctx.outDir, fingerprint));
  std::vector<int64_t> toCompute;
  // (With 3D Tiles every tile: parents are made from their children, the
  // finished ones computed again but not written again.)
  for (int64_t i = 0; i < ctx.plan.tileCount(); ++i) {
    bool needed = !finished.count(i) || config.formats.tiles3d;
    const TileKey k = ctx.plan.keyOf(i);
    const TileKey around[4] = {{k.row, k.col - 1}, {k.row, k.col + 1}, {k.row - 1, k.col}, {k.row + 1, k.col}};
    for (const TileKey& n : around) {
      if (n.row >= 0 && n.col >= 0 && n.row < ctx.plan.Nh && n.col < ctx.plan.Nw && !finished.count(ctx.plan.indexOf(n)))
        needed = true;
    }
    if (needed) toCompute.push_back(i);
  }
  if (ctx.streamsByColumns())
    std::stable_sort(toCompute.begin(), toCompute.end(), [&](int64_t a, int64_t b) {
      const TileKey ka = ctx.plan.keyOf(a), kb = ctx.plan.keyOf(b);
      return ka.col != kb.col ? ka.col < kb.col : ka.row < kb.row;
    });

  const int threads = config.threads > 0 ? config.threads : oneapi::tbb::info::default_concurrency();
  oneapi::tbb::global_control parallelism(oneapi::tbb::global_control::max_allowed_parallelism,
                                          static_cast<std::size_t>(threads));
  const int64_t tileCount = ctx.plan.tileCount();
  const std::size_t tokens = static_cast<std::size_t>(config.denseTiles > 0 ? config.denseTiles : 2 * threads);

  // 3D Tiles: parent levels, each a 2 x 2 coarser tiling, up to a single root.
  LodLevels lod;
  if (config.formats.tiles3d) {
    for (int level = 1; (level == 1 ? ctx.plan : lod.contexts.back()->plan).tileCount() > 1; ++level) {
      auto lc = std::make_unique<RunContext>();
      LANDMESH_RETURN_IF_ERROR(makeLevelContext(ctx, level, lc.get()));
      lod.results.emplace_back(static_cast<std::size_t>(lc->plan.tileCount()));
      lod.contexts.push_back(std::move(lc));
    }
  }
  RunTotals totals(ctx.plan);
  Progress progress(tileCount, config.quiet);
  PreviewStream preview(ctx);
  runGraph(ctx, toCompute, finished, &manifest, totals, progress, tokens, &lod, &preview);
  progress.finish();

  if (totals.done() != tileCount && totals.fatalStatus().isOk()) {
    totals.fatal(Status::runtime("internal error: " + std::to_string(totals.done()) + " of " +
                                 std::to_string(tileCount) + " tiles left the graph"));
  }
  std::vector<std::vector<TileResult>> levelResults{totals.results()};
  // Scene-wide files only describe complete runs: after a tile failed, the
  // report lists it and a --resume writes them.
  const bool complete = totals.fatalStatus().isOk() && totals.failureStatus().isOk();
  if (config.formats.tiles3d && complete) {
    for (std::size_t l = 0; l < lod.contexts.size() && totals.fatalStatus().isOk(); ++l) {
      for (const TileResult& r : lod.results[l]) {
        if (!r.status.isOk()) {
          totals.fatal(r.status.withContext("3D Tiles level " + std::to_string(l + 1)));
          break;
        }
      }
      levelResults.push_back(lod.results[l]);
    }
    if (totals.fatalStatus().isOk()) {
      std::vector<const RunContext*> contexts{&ctx};
      for (auto& lc : lod.contexts) contexts.push_back(lc.get());
      Status s = writeTileset(ctx, contexts, levelResults);
      if (s.isOk())  // a browser viewer of tileset.json
        s = writeFileAtomic(ctx.outDir / "index.html", ctx.tmpDir, formatViewerPage(ctx.outDir.filename().string()));
      if (!s.isOk()) totals.fatal(s);
    }
  }
  // The scene root lists the tiles that were written.
  if (config.formats.vrml && complete && totals.fatalStatus().isOk()) {
    SceneBounds bounds{ctx.frame.widthMetres(), ctx.frame.heightMetres(), totals.zmin(), totals.zmax()};
    Status s = writeFileAtomic(ctx.outDir / "scene.wrl", ctx.tmpDir,
                               formatVrmlScene(totals.writtenTileNames(), bounds,
                                               "origin " + std::to_string(ctx.origin[0]) + " " +
                                                   std::to_string(ctx.origin[1]) + " 0 (x = E - x0, y up, z = -(N - y0))"));
    if (!s.isOk()) totals.fatal(s);
  }
  if (complete && totals.fatalStatus().isOk()) {
    Status s = preview.finish();
    if (!s.isOk()) totals.fatal(s);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome->report = buildReport(ctx, totals, threads, tokens, seconds);
  if (config.formats.tiles3d) {
    nlohmann::json levels = nlohmann::json::array();
    for (std::size_t L = 1; L < levelResults.size(); ++L) {
      int64_t tris = 0, merged = 0;
      double maxError = 0, simplifySeconds = 0, allSeconds = 0;
      for (const TileResult& r : levelResults[L]) {
        tris += r.trianglesOut, merged += r.trianglesIn, maxError = std::max(maxError, r.error.max);
        simplifySeconds += r.seconds.simplify;
        allSeconds += r.seconds.simplify + r.seconds.texture + r.seconds.write;
      }
      levels.push_back({{"level", L}, {"tiles", levelResults[L].size()}, {"triangles", tris},
                        {"children_triangles", merged}, {"max_error", maxError},
                        {"sampling", lod.contexts[L - 1]->config.tiling.sampling},
                        {"thread_seconds", {{"build", simplifySeconds}, {"all", allSeconds}}}});
    }
    outcome->report["lod_levels"] = levels;
  }
  Status reportStatus =
      writeFileAtomic(ctx.outDir / "report.json", ctx.tmpDir, outcome->report.dump(2) + "\n");
  outcome->summary = summaryLine(ctx, totals, seconds);
  if (!totals.fatalStatus().isOk()) return totals.fatalStatus();
  if (!reportStatus.isOk()) return reportStatus;
  return totals.failureStatus();
}

}  // namespace landmesh
