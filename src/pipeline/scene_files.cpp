#include "scene_files.hpp"

#include <string>

#include "landmesh/io/atomic_file.hpp"
#include "landmesh/io/tile_formats.hpp"
#include "landmesh/io/viewer_page.hpp"
#include "tileset_nodes.hpp"

namespace landmesh {
namespace {

// A scene-wide file (with --update: only when its bytes change).
Status putSceneFile(const RunContext& ctx, const std::string& name, std::string_view data) {
  return ctx.keepUnchangedFiles ? writeFileIfChanged(ctx.outDir / name, ctx.tmpDir, data)
                                : writeFileAtomic(ctx.outDir / name, ctx.tmpDir, data);
}

Status writeTileset(const RunContext& ctx, const LodLevels& lod, const std::vector<std::vector<TileResult>>& levels) {
  std::vector<const RunContext*> contexts{&ctx};
  for (const auto& lc : lod.contexts) contexts.push_back(lc.get());
  std::vector<TilesetNode> nodes;
  int root = -1;
  LANDMESH_RETURN_IF_ERROR(tilesetNodes(contexts, levels, &nodes, &root));
  LANDMESH_RETURN_IF_ERROR(putSceneFile(ctx, "tileset.json", formatTileset(nodes, root)));
  return putSceneFile(ctx, "index.html", formatViewerPage(ctx.outDir.filename().string()));
}

Status writeVrmlRoot(const RunContext& ctx, const RunTotals& totals) {
  const SceneBounds bounds{ctx.frame.widthMetres(), ctx.frame.heightMetres(), totals.zmin(), totals.zmax()};
  const std::string origin = "origin " + std::to_string(ctx.origin[0]) + " " + std::to_string(ctx.origin[1]) +
                             " 0 (x = E - x0, y up, z = -(N - y0))";
  return putSceneFile(ctx, "scene.wrl", formatVrmlScene(totals.writtenTileNames(), bounds, origin));
}

}  // namespace

std::vector<std::vector<TileResult>> writeSceneFiles(const RunContext& ctx, const LodLevels& lod, RunTotals& totals,
                                                     PreviewStream& preview) {
  std::vector<std::vector<TileResult>> levels{totals.results()};
  const bool complete = totals.fatalStatus().isOk() && totals.failureStatus().isOk();
  if (!complete) return levels;
  if (ctx.config.formats.tiles3d) {
    for (std::size_t l = 0; l < lod.contexts.size() && totals.fatalStatus().isOk(); ++l) {
      for (const TileResult& r : lod.results[l]) {
        if (!r.status.isOk()) {
          totals.fatal(r.status.withContext("3D Tiles level " + std::to_string(l + 1)));
          break;
        }
      }
      levels.push_back(lod.results[l]);
    }
    if (totals.fatalStatus().isOk()) {
      const Status s = writeTileset(ctx, lod, levels);
      if (!s.isOk()) totals.fatal(s);
    }
  }
  if (ctx.config.formats.vrml && totals.fatalStatus().isOk()) {
    const Status s = writeVrmlRoot(ctx, totals);
    if (!s.isOk()) totals.fatal(s);
  }
  if (totals.fatalStatus().isOk()) {
    const Status s = preview.finish();
    if (!s.isOk()) totals.fatal(s);
  }
  return levels;
}

}  // namespace landmesh
