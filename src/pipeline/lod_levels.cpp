#include "lod_levels.hpp"

#include <algorithm>
#include <string>

#include "landmesh/pipeline/manifest.hpp"

namespace landmesh {
namespace {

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

}  // namespace

LodLevels::LodLevels() = default;
LodLevels::~LodLevels() = default;
LodLevels::LodLevels(LodLevels&&) noexcept = default;

Status makeLodLevels(const RunContext& leaves, LodLevels* out) {
  for (int level = 1; (level == 1 ? leaves.plan : out->contexts.back()->plan).tileCount() > 1; ++level) {
    auto lc = std::make_unique<RunContext>();
    LANDMESH_RETURN_IF_ERROR(makeLevelContext(leaves, level, lc.get()));
    out->results.emplace_back(static_cast<std::size_t>(lc->plan.tileCount()));
    out->contexts.push_back(std::move(lc));
  }
  return Status::ok();
}

ResultPtr buildParentTile(const RunContext& ctx, const LodJob& job, LodChild* next) {
  try {
    return lodStage(ctx, job, next);
  } catch (const std::exception& e) {
    auto result = std::make_shared<TileResult>();
    result->key = job.key;
    result->status = Status::runtime("3D Tiles parent lod" + std::to_string(ctx.level) + "/" + job.key.name() + ": " +
                                     e.what());
    if (next) {
      next->piece.reset();
      next->status = result->status;
    }
    return result;
  }
}

nlohmann::json lodLevelsJson(const LodLevels& lod, const std::vector<std::vector<TileResult>>& levels) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t L = 1; L < levels.size(); ++L) {
    int64_t tris = 0, merged = 0;
    double maxError = 0, simplifySeconds = 0, allSeconds = 0;
    for (const TileResult& r : levels[L]) {
      tris += r.trianglesOut, merged += r.trianglesIn, maxError = std::max(maxError, r.error.max);
      simplifySeconds += r.seconds.simplify;
      allSeconds += r.seconds.simplify + r.seconds.texture + r.seconds.globe + r.seconds.write;
    }
    out.push_back({{"level", L}, {"tiles", levels[L].size()}, {"triangles", tris},
                   {"children_triangles", merged}, {"max_error", maxError},
                   {"sampling", lod.contexts[L - 1]->config.tiling.sampling},
                   {"thread_seconds", {{"build", simplifySeconds}, {"all", allSeconds}}}});
  }
  return out;
}

}  // namespace landmesh
