#include "landmesh/pipeline/tile_stages.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <tuple>

#include "landmesh/cut/cut_to_core.hpp"
#include "landmesh/fill/fill_small_holes.hpp"
#include "landmesh/geo/globe_tile.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/io/atomic_file.hpp"
#include "landmesh/io/gltf_writer.hpp"
#include "landmesh/io/mesh_codec.hpp"
#include "landmesh/io/tile_formats.hpp"
#include "landmesh/pipeline/tile_hashes.hpp"
#include "landmesh/stitch/refine_vertical_error.hpp"
#include "landmesh/core/triangle_raster.hpp"
#include "landmesh/texture/texture_tile.hpp"
#include "preview_stream.hpp"

namespace landmesh {
namespace {

class StageTimer {
 public:
  explicit StageTimer(double& slot) : slot_(slot), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() { slot_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  double& slot_;
  std::chrono::steady_clock::time_point start_;
};

void fail(TileResult& r, const Status& s) { r.status = s.withContext("tile " + r.key.name()); }

}  // namespace

Status makeRunContext(const RunConfig& config, RunContext* ctx) {
  ctx->config = config;
  LANDMESH_RETURN_IF_ERROR(inspectRaster(config.dsmPath, "--dsm", &ctx->dsm));
  if (!config.orthoPath.empty()) {
    RasterInfo ortho;
    LANDMESH_RETURN_IF_ERROR(inspectRaster(config.orthoPath, "--ortho", &ortho));
    ctx->ortho = ortho;
  }
  // --crs: the DSM's CRS, and the orthophoto's when its file names none.
  LANDMESH_RETURN_IF_ERROR(checkGeoOptions(config.geo));
  if (!config.geo.crs.empty()) {
    LANDMESH_RETURN_IF_ERROR(assignCrs(config.geo.crs, "--crs", &ctx->dsm));
    if (ctx->ortho && ctx->ortho->crsWkt.empty()) LANDMESH_RETURN_IF_ERROR(assignCrs(config.geo.crs, "--crs", &*ctx->ortho));
  }
  LANDMESH_RETURN_IF_ERROR(validateInputs(ctx->dsm, ctx->ortho ? &*ctx->ortho : nullptr));
  LANDMESH_RETURN_IF_ERROR(makeTilePlan(ctx->dsm.width, ctx->dsm.height, config.tiling, &ctx->plan));
  if (config.formats.tiles3d) {
    Georeference globe;
    LANDMESH_RETURN_IF_ERROR(resolveGeoreference(ctx->dsm.path, ctx->dsm.crsWkt, config.geo, ctx->dsm.west(),
                                                 ctx->dsm.south(), ctx->dsm.east(), ctx->dsm.north(), &globe));
    ctx->globe = std::move(globe);
  }
  if (config.fillHoles < 0)
    return Status::badInput("--fill-holes: must be >= 0 sampled pixels, got " + std::to_string(config.fillHoles));
  // The fill reads a margin of PX around each window: up to a tile's width
  // it costs a few rows of pixels; a hole wider than a tile is no small hole.
  if (config.fillHoles > ctx->plan.Cs)
    return Status::badInput("--fill-holes " + std::to_string(config.fillHoles) + " is larger than a tile (Cs = " +
                            std::to_string(ctx->plan.Cs) + " sampled pixels); holes that wide are not small");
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

void noteAssumedHeights(const RunContext& ctx) {
  if (ctx.globe && ctx.globe->verticalSource == "assumed" && !ctx.config.quiet)
    std::fprintf(stderr,
                 "landmesh: note: --dsm %s names no vertical CRS; 3D Tiles take its heights as ellipsoidal (give "
                 "--vertical-crs EPSG:N if they are not, or --vertical-crs ellipsoidal to confirm)\n",
                 ctx.dsm.path.c_str());
}

bool RunContext::streamsByColumns() const {
  auto tiled = [](const RasterInfo& r) { return r.blockWidth > 0 && r.blockWidth < r.width; };
  return plan.Nh < plan.Nw && tiled(dsm) && (!ortho || tiled(*ortho));
}

const TileBudget* RunContext::budgetOf(TileKey k) const {
  if (ratioBudget.tiles.empty()) return nullptr;
  return &ratioBudget.tiles[static_cast<std::size_t>(plan.indexOf(k))];
}

Rect RunContext::coreGround(TileKey k) const {
  const PixelRect c = plan.core(k);
  return {frame.edgeX(c.x0), frame.edgeY(c.y1), frame.edgeX(c.x1), frame.edgeY(c.y0)};
}

CutSides RunContext::cutSides(TileKey k) const {
  return {plan.hasWest(k), plan.hasEast(k), plan.hasNorth(k), plan.hasSouth(k)};
}

SeamLine RunContext::seamLine(TileKey k, Side side) const {
  const Rect c = coreGround(k);
  switch (side) {
    case kWest: return {true, c.xmin};
    case kEast: return {true, c.xmax};
    case kNorth: return {false, c.ymax};
    default: return {false, c.ymin};
  }
}

namespace {

// The part `inner` (sampled pixels of the raster) of `wide`, which holds the
// larger rectangle `outer`.
void cropGrid(const HeightGrid& wide, const PixelRect& outer, const PixelRect& inner, HeightGrid* out) {
  const int dx = static_cast<int>(inner.x0 - outer.x0), dy = static_cast<int>(inner.y0 - outer.y0);
  out->width = static_cast<int>(inner.width());
  out->height = static_cast<int>(inner.height());
  out->z.resize(static_cast<std::size_t>(out->width) * static_cast<std::size_t>(out->height));
  for (int j = 0; j < out->height; ++j)
    std::copy_n(wide.z.begin() + static_cast<std::ptrdiff_t>(wide.index(dx, dy + j)), out->width,
                out->z.begin() + static_cast<std::ptrdiff_t>(out->index(0, j)));
  out->xs.assign(wide.xs.begin() + dx, wide.xs.begin() + dx + out->width);
  out->ys.assign(wide.ys.begin() + dy, wide.ys.begin() + dy + out->height);
  out->colors.clear();
}

// Reads the heights of `window` with --fill-holes PX applied: the window is
// read with a margin of PX sampled pixels (clipped to the raster), the small
// holes of that wider grid are filled, and the window is kept. By
// fillSmallHoles' window contract the kept heights are those of the whole
// raster filled at once, whatever the tile size, overlap or thread count.
// `filled` gets a flag per sampled pixel of the window.
Status readFilledHeights(const RunContext& ctx, TileReader& reader, const PixelRect& window, HeightGrid* grid,
                         std::vector<uint8_t>* filled) {
  const int64_t px = ctx.config.fillHoles;
  const PixelRect wide{std::max<int64_t>(0, window.x0 - px), std::max<int64_t>(0, window.y0 - px),
                       std::min(ctx.plan.Ws, window.x1 + px), std::min(ctx.plan.Hs, window.y1 + px)};
  HeightGrid read;
  LANDMESH_RETURN_IF_ERROR(reader.readHeights(wide, &read));
  const OpenSides open{wide.x0 > 0, wide.x1 < ctx.plan.Ws, wide.y0 > 0, wide.y1 < ctx.plan.Hs};
  std::vector<uint8_t> flags(read.z.size(), 0);
  fillSmallHoles(read.z.data(), read.width, read.height, static_cast<int>(px), open, flags.data());
  cropGrid(read, wide, window, grid);
  filled->assign(grid->z.size(), 0);
  const int dx = static_cast<int>(window.x0 - wide.x0), dy = static_cast<int>(window.y0 - wide.y0);
  for (int j = 0; j < grid->height; ++j)
    std::copy_n(flags.begin() + static_cast<std::ptrdiff_t>(read.index(dx, dy + j)), grid->width,
                filled->begin() + static_cast<std::ptrdiff_t>(grid->index(0, j)));
  return Status::ok();
}

}  // namespace

void readStage(const RunContext& ctx, TileReader& reader, DenseTile& tile) {
  StageTimer timer(tile.result.seconds.read);
  const PixelRect window = ctx.plan.meshWindow(tile.result.key);
  std::vector<uint8_t> filled;
  Status s = ctx.config.fillHoles > 0 ? readFilledHeights(ctx, reader, window, &tile.grid, &filled)
                                      : reader.readHeights(window, &tile.grid);
  if (s.isOk()) {
    // The core's filled and still open pixels (cores partition the raster,
    // so the tiles' counts add up to the raster's).
    const PixelRect core = ctx.plan.core(tile.result.key);
    for (int64_t j = core.y0 - window.y0; j < core.y1 - window.y0; ++j)
      for (int64_t i = core.x0 - window.x0; i < core.x1 - window.x0; ++i) {
        const std::size_t k = tile.grid.index(static_cast<int>(i), static_cast<int>(j));
        tile.result.openPixels += std::isnan(tile.grid.z[k]);
        if (!filled.empty()) tile.result.filledPixels += filled[k];
      }
  }
  // Colours join the simplification error (kGreedy has none).
  const SimplifyOptions& so = ctx.config.simplifyOptions;
  const bool wantColors =
      ctx.config.simplify && so.colorWeight > 0 && so.method != SimplifyMethod::kGreedy && reader.hasOrtho();
  if (s.isOk() && wantColors) s = reader.readColors(window, &tile.grid);
  if (s.isOk()) tile.result.inputHash = gridInputsHash(tile.grid);
  // --ratio: the tile's share of the budget is an input too (it moves
  // when another tile's surface does).
  if (const TileBudget* b = ctx.budgetOf(tile.result.key); s.isOk() && b)
    tile.result.inputHash = withBudgetHash(tile.result.inputHash, *b);
  if (!s.isOk()) fail(tile.result, s);
}

void meshStage(const RunContext& ctx, DenseTile& tile) {
  if (!tile.result.status.isOk()) return;
  StageTimer timer(tile.result.seconds.mesh);
  // Simplification takes the grid mesh from the grid itself (simplifyGrid:
  // it is built only where the bulk stage cannot start from the grid).
  if (!ctx.config.simplify) tile.mesh = buildGridMesh(tile.grid);
  // Grid triangles of the core: those whose centroid lies in it (half-open),
  // so that the tiles' counts add up to the whole raster's grid.
  tile.result.trianglesIn = gridTrianglesInCore(tile.grid, ctx.coreGround(tile.result.key));
}

void simplifyStage(const RunContext& ctx, DenseTile& tile) {
  if (!tile.result.status.isOk() || !ctx.config.simplify) return;
  StageTimer timer(tile.result.seconds.simplify);
  SimplifyOptions options = ctx.config.simplifyOptions;
  options.cutHoleCornersInside = ctx.coreGround(tile.result.key);
  options.ratioRegion = options.cutHoleCornersInside;  // the ratio counts what the tile keeps
  options.cutLines = options.cutHoleCornersInside;     // the cut stage cuts along the core's lines
  options.refitBorderHeights = true;  // the window border is overlap (cut away) or the raster's edge
  if (const TileBudget* b = ctx.budgetOf(tile.result.key)) {
    options.budgetTriangles = std::max<int64_t>(b->triangles, 1);
    options.budgetBound = b->bound;
  }
  tile.mesh = simplifyGrid(tile.grid, options);
}

ParkedPtr cutStage(const RunContext& ctx, DenseTile& tile) {
  auto parked = std::make_shared<ParkedTile>();
  parked->result = tile.result;
  TileResult& r = parked->result;
  if (r.status.isOk()) {
    StageTimer timer(r.seconds.cut);
    const TileKey k = r.key;
    const Rect core = ctx.coreGround(k);
    const CutSides sides = ctx.cutSides(k);
    // Snap within 5e-5 pixel: half the simplifier's smallest triangle height.
    const GridFrame frame = GridFrame::of(tile.grid);
    TileMesh cut = cutToCore(tile.mesh, core, sides, kCutSnapPixels * std::min(frame.dx, frame.dy));
    pinSeamEnds(cut, tile.grid, core, sides);
    r.trianglesOut = static_cast<int64_t>(cut.triangles.size());
    const bool has[4] = {sides.west, sides.east, sides.north, sides.south};
    for (int s = 0; s < 4; ++s) {
      if (has[s]) parked->sides[s] = extractSeamSide(cut, ctx.seamLine(k, static_cast<Side>(s)));
      if (has[s]) r.sideHashes[s] = seamSideHash(parked->sides[s]);
    }
    Status st = packMesh(cut, &parked->packedMesh);
    if (st.isOk()) st = packGrid(tile.grid, &parked->packedGrid);
    if (!st.isOk()) fail(r, st);
  }
  // Release the dense data now: the token goes back right after this.
  tile.grid = HeightGrid();
  tile.mesh = TileMesh();
  return parked;
}

Status stitchStage(const RunContext& ctx, WriteJob& job, TileMesh* mesh, VerticalError* error, HeightGrid* gridOut) {
  const TileKey k = job.tile->result.key;
  HeightGrid grid;
  Status st = job.tile->unspill();
  if (st.isOk()) st = unpackMesh(job.tile->packedMesh, mesh);
  if (st.isOk()) st = unpackGrid(job.tile->packedGrid, &grid);
  std::vector<uint8_t>().swap(job.tile->packedMesh);
  std::vector<uint8_t>().swap(job.tile->packedGrid);
  if (!st.isOk()) return st;
  for (int s = 0; s < 4; ++s) {
    if (job.stitched[s]) applySeam(*mesh, ctx.seamLine(k, static_cast<Side>(s)), job.merged[s]);
  }
  const Rect core = ctx.coreGround(k);
  // Stitching and pinned seam ends tilt triangles at the seams: restore the
  // bound (inserting interior points only, so the seams stay shared). Only
  // the triangles at the core's lines changed since the simplifier (the cut
  // and the stitching touch nothing else).
  if (ctx.config.simplify && ctx.config.simplifyOptions.ratio <= 0) {
    refineToMaxError(*mesh, grid, core, ctx.config.simplifyOptions.maxError, true);
  } else if (const TileBudget* b = ctx.config.simplify ? ctx.budgetOf(k) : nullptr) {
    refineToMaxError(*mesh, grid, core, b->bound, true);  // --ratio: the seams to the tile's bound
  }
  if (error) *error = measureVerticalError(*mesh, grid, core);
  if (gridOut) *gridOut = std::move(grid);
  return Status::ok();
}

namespace {

void noteHeightRange(const TileMesh& mesh, TileResult& r) {
  r.trianglesOut = static_cast<int64_t>(mesh.triangles.size());
  r.zmin = mesh.positions.empty() ? 0.0 : mesh.positions[0].z;
  r.zmax = r.zmin;
  for (const Vec3& p : mesh.positions) r.zmin = std::min(r.zmin, p.z), r.zmax = std::max(r.zmax, p.z);
}

// The texture size of a core at ctx's level: a parent level has as many
// texels as a leaf, so 2^L times coarser.
std::pair<int, int> levelTextureSize(const RunContext& ctx, const Rect& core) {
  auto [w, h] = textureSize(*ctx.ortho, core);
  if (ctx.level > 0) {
    w = std::max(1, (w + (1 << ctx.level) - 1) >> ctx.level);
    h = std::max(1, (h + (1 << ctx.level) - 1) >> ctx.level);
  }
  return {w, h};
}

// With 3D Tiles, the tile's mesh in its own frame on the globe (in
// `placed`), and where it is in r.globe; nothing otherwise.
Status placeForTileset(const RunContext& ctx, const TileMesh& mesh, const Rect& core, TileResult& r,
                       GlobeTile* placed) {
  if (!ctx.globe) return Status::ok();
  StageTimer timer(r.seconds.globe);
  LANDMESH_RETURN_IF_ERROR(placeOnGlobe(mesh, core, ctx.origin[0], ctx.origin[1], *ctx.globe, placed));
  r.globe.placed = true;
  r.globe.frameOrigin = placed->frame.origin;
  r.globe.hasBox = !placed->empty();
  r.globe.lo = placed->lo;
  r.globe.hi = placed->hi;
  r.globe.positionError = r.globe.hasBox ? glbPositionError(placed->lo, placed->hi, ctx.config.glb) : 0.0;
  return Status::ok();
}

// Writes the tile's files in ctx's formats (and the texture when `jpeg` is
// not empty), recording each name and checksum in r.files. The glb is
// `placed`'s mesh when given (3D Tiles), `mesh` otherwise.
Status writeTileFiles(const RunContext& ctx, const TileMesh& mesh, const GlobeTile* placed, const Rect& core,
                      const std::vector<uint8_t>& jpeg, TileResult& r) {
  TileText text;
  text.name = r.key.name();
  text.origin[0] = ctx.origin[0];
  text.origin[1] = ctx.origin[1];
  text.origin[2] = ctx.origin[2];
  // Writes one file of the tile atomically and records its checksum.
  auto put = [&](const std::string& name, std::string_view data) {
    r.files.emplace_back(name, checksum64(data));
    if (!ctx.keepUnchangedFiles) {
      ++r.filesWritten;
      return writeFileAtomic(ctx.tilesDir / name, ctx.tmpDir, data);
    }
    bool written = false;
    const Status s = writeFileIfChanged(ctx.tilesDir / name, ctx.tmpDir, data, &written);
    r.filesWritten += written;
    return s;
  };
  std::vector<Uv> uv;
  Status st;
  if (!jpeg.empty()) {
    text.textureFile = text.name + ".jpg";
    st = put(text.textureFile, std::string_view(reinterpret_cast<const char*>(jpeg.data()), jpeg.size()));
    uv = projectTextureCoordinates(mesh, core);
  }
  if (st.isOk() && ctx.config.formats.obj) {
    st = put(text.name + ".mtl", formatMtl(text));
    if (st.isOk()) st = put(text.name + ".obj", formatObj(mesh, uv, text));
  }
  if (st.isOk() && ctx.config.formats.vrml) st = put(text.name + ".wrl", formatVrmlTile(mesh, uv, text));
  if (st.isOk() && ctx.config.formats.glb) {
    text.tileFrame = placed != nullptr;
    st = put(text.name + ".glb",
             formatGlb(placed ? placed->mesh : mesh, uv, jpeg.empty() ? nullptr : &jpeg, text, ctx.config.glb));
  }
  return st;
}

}  // namespace

ResultPtr writeStage(const RunContext& ctx, TileReader* reader, WriteJob& job, LodChild* piece, bool writeFiles) {
  auto result = std::make_shared<TileResult>(job.tile->result);
  TileResult& r = *result;
  const TileKey k = r.key;
  if (piece) piece->key = k;
  r.stitchedWith = job.stitchedWith;
  if (!r.status.isOk()) {
    if (piece) piece->status = r.status;
    return result;
  }
  TileMesh mesh;
  HeightGrid grid;
  {
    StageTimer timer(r.seconds.stitch);
    Status st = stitchStage(ctx, job, &mesh, &r.error, piece ? &grid : nullptr);
    if (!st.isOk()) {
      fail(r, st);
      if (piece) piece->status = r.status;
      return result;
    }
    noteHeightRange(mesh, r);
  }
  const Rect core = ctx.coreGround(k);
  std::vector<uint8_t> jpeg, rgb;
  int tw = 0, th = 0;
  Status st;
  if (ctx.ortho && reader) {
    StageTimer timer(r.seconds.texture);
    std::tie(tw, th) = levelTextureSize(ctx, core);
    st = reader->readTexture(core, tw, th, &rgb);
    if (st.isOk() && ctx.level == 0) r.inputHash = withTextureHash(r.inputHash, rgb);
    if (st.isOk() && writeFiles) st = encodeJpeg(rgb.data(), tw, th, ctx.config.jpegQuality, &jpeg);
  }
  if (writeFiles) {
    GlobeTile placed;
    if (st.isOk()) st = placeForTileset(ctx, mesh, core, r, &placed);
    StageTimer timer(r.seconds.write);
    if (st.isOk()) st = writeTileFiles(ctx, mesh, ctx.globe ? &placed : nullptr, core, jpeg, r);
    // This tile's patch of preview.png, kept for the end of the run (and a resume).
    if (st.isOk() && ctx.level == 0) {
      const std::vector<Uv> uv = rgb.empty() ? std::vector<Uv>() : projectTextureCoordinates(mesh, core);
      const PreviewPatch patch = paintPreviewPatch(ctx.preview, core, mesh, uv, rgb.empty() ? nullptr : rgb.data(), tw, th);
      // Its row's kept band of preview.png goes first (preview_stream.hpp);
      // an unchanged patch (--update) leaves it.
      const std::filesystem::path patchPath = ctx.outDir / ".landmesh" / "preview" / (k.name() + ".patch");
      const std::string bytes = encodePatch(patch);
      std::string old;
      std::error_code ec;
      if (!ctx.keepUnchangedFiles || !readFile(patchPath, &old).isOk() || old != bytes) {
        std::filesystem::remove(previewBandPath(ctx.outDir, k.row), ec);
        st = writeFileAtomic(patchPath, ctx.tmpDir, bytes);
      }
    }
  }
  if (!st.isOk()) fail(r, st);
  if (piece) {
    piece->status = r.status;
    if (r.status.isOk()) {
      const PixelRect window = ctx.plan.meshWindow(k);
      piece->piece = std::make_shared<LodPiece>(makeLodPiece(k, std::move(mesh), grid, window.x0, window.y0,
                                                             ctx.plan.core(k), core, rgb.empty() ? nullptr : rgb.data(),
                                                             tw, th));
    }
  }
  return result;
}

ResultPtr lodStage(const RunContext& ctx, const LodJob& job, LodChild* next) {
  auto result = std::make_shared<TileResult>();
  TileResult& r = *result;
  r.key = job.key;
  if (next) next->key = job.key;
  std::vector<const LodPiece*> children;
  for (const LodChild& c : job.children) {
    if (!c.status.isOk() || !c.piece) {
      r.status = Status::runtime("3D Tiles parent lod" + std::to_string(ctx.level) + "/" + job.key.name() +
                                 ": child " + c.key.name() + " failed");
      if (next) next->status = r.status;
      return result;
    }
    children.push_back(c.piece.get());
  }
  const TileKey k = job.key;
  const Rect core = ctx.coreGround(k);
  LodParentSpec spec;
  spec.core = ctx.plan.core(k);
  spec.coreGround = core;
  spec.west = ctx.plan.hasWest(k);
  spec.east = ctx.plan.hasEast(k);
  spec.north = ctx.plan.hasNorth(k);
  spec.south = ctx.plan.hasSouth(k);
  spec.maxError = ctx.config.simplifyOptions.maxError;
  spec.simplify = ctx.config.simplifyOptions;
  if (ctx.ortho) std::tie(spec.textureW, spec.textureH) = levelTextureSize(ctx, core);
  LodParent parent;
  {
    StageTimer timer(r.seconds.simplify);
    parent = buildLodParent(children, spec);
  }
  r.trianglesIn = parent.trianglesMerged;
  r.error = parent.error;
  noteHeightRange(parent.mesh, r);
  std::vector<uint8_t> jpeg;
  Status st;
  if (!parent.rgb.empty()) {
    StageTimer timer(r.seconds.texture);
    st = encodeJpeg(parent.rgb.data(), spec.textureW, spec.textureH, ctx.config.jpegQuality, &jpeg);
  }
  {
    GlobeTile placed;
    if (st.isOk()) st = placeForTileset(ctx, parent.mesh, core, r, &placed);
    StageTimer timer(r.seconds.write);
    if (st.isOk()) st = writeTileFiles(ctx, parent.mesh, ctx.globe ? &placed : nullptr, core, jpeg, r);
  }
  if (!st.isOk()) r.status = st.withContext("3D Tiles parent lod" + std::to_string(ctx.level) + "/" + k.name());
  if (next) {
    next->status = r.status;
    if (r.status.isOk())
      next->piece = std::make_shared<LodPiece>(makeLodPiece(k, std::move(parent.mesh), parent.grid, spec.core.x0,
                                                            spec.core.y0, spec.core, core,
                                                            parent.rgb.empty() ? nullptr : parent.rgb.data(),
                                                            spec.textureW, spec.textureH));
  }
  return result;
}

}  // namespace landmesh
