// The 3D Tiles parent levels of a run: their contexts (each level a 2 x 2
// coarser tiling of the one below, up to a single root tile), the building
// of one parent, and what report.json says about the levels.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {

class Manifest;

struct LodLevels {
  std::vector<std::unique_ptr<RunContext>> contexts;  // [L - 1] is level L
  std::vector<std::vector<TileResult>> results;       // [L - 1] by tile index of level L
  // [L - 1]: level L's records, DIR/.landmesh/lod/L (one-machine runs, for
  // --update), each parent appended once built; empty otherwise.
  std::vector<std::unique_ptr<Manifest>> manifests;
  LodLevels();
  ~LodLevels();
  LodLevels(LodLevels&&) noexcept;
};

// Levels 1..top above `leaves` (level 0), until a level has a single tile;
// none when the leaves are a single tile. Level L's tiles are 2^L times
// larger in ground extent and sampled 2^L times coarser (so each has as
// many sampled pixels as a leaf), its error bound is 2^L times the leaves',
// and its glb files go under tiles/lodL (created here). A parent's core is
// exactly the union of its 2 x 2 children's cores. kRuntime naming the
// folder when it cannot be created.
Status makeLodLevels(const RunContext& leaves, LodLevels* out);

// Builds and writes parent `job` of level ctx.level (lodStage), and with
// `next` its own piece for its parent. An exception (allocation failure)
// becomes the parent's status, naming lodL/R_C, and `next`'s.
ResultPtr buildParentTile(const RunContext& ctx, const LodJob& job, LodChild* next);

// report.json's lod_levels: per parent level (levels[1..], levels[0] being
// the leaves) its tiles, triangles, children's triangles, largest error,
// sampling and thread-seconds.
nlohmann::json lodLevelsJson(const LodLevels& lod, const std::vector<std::vector<TileResult>>& levels);

}  // namespace landmesh
