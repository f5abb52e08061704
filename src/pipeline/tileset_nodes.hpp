// tileset.json's tree from the results of every level of a run.
#pragma once

#include <vector>

#include "landmesh/io/tileset_writer.hpp"
#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {

// The nodes over the leaves (level 0) and the parent levels: levelCtx[L]
// and levels[L] (by tile index of level L) for L = 0 .. top, the top level
// a single tile. A tile without triangles (all nodata) has no content, and
// a tile with neither content nor children is left out, so that viewers
// fetch nothing empty (its .glb is still written); the root stays. A
// parent's geometric error covers its children's (its box is made to hold
// theirs by formatTileset). Each node is in its tile's frame on the globe
// (TileResult::globe). Sets `root` to the root's index; kRuntime when the
// root was not built or a tile has no place on the globe.
Status tilesetNodes(const std::vector<const RunContext*>& levelCtx, const std::vector<std::vector<TileResult>>& levels,
                    std::vector<TilesetNode>* nodes, int* root);

}  // namespace landmesh
