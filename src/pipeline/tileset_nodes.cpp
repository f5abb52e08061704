#include "tileset_nodes.hpp"

#include "landmesh/geo/local_frame.hpp"

#include <algorithm>
#include <string>

namespace landmesh {
namespace {

// Tile k of level L, before its children are added: in its own frame on
// the globe, where its writer put it (TileResult::globe).
TilesetNode levelNode(std::size_t L, TileKey k, const TileResult& r) {
  TilesetNode n;
  const bool hasContent = r.trianglesOut > 0;
  if (hasContent) n.uri = "tiles/" + (L == 0 ? std::string() : "lod" + std::to_string(L) + "/") + k.name() + ".glb";
  n.frame = eastNorthUpAt(r.globe.frameOrigin);
  n.hasContentBox = hasContent && r.globe.hasBox;
  n.lo = r.globe.lo;
  n.hi = r.globe.hi;
  n.positionError = r.globe.positionError;
  n.geometricError = L == 0 || !hasContent ? 0.0 : r.error.max;
  return n;
}

// Adds the kept children of parent k (level L) from level L - 1.
void addChildren(const RunContext& childCtx, const std::vector<int>& childNode, TileKey k,
                 const std::vector<TilesetNode>& nodes, TilesetNode* n) {
  for (int64_t dr = 0; dr < 2; ++dr)
    for (int64_t dc = 0; dc < 2; ++dc) {
      const TileKey c{2 * k.row + dr, 2 * k.col + dc};
      if (c.row >= childCtx.plan.Nh || c.col >= childCtx.plan.Nw) continue;
      const int child = childNode[static_cast<std::size_t>(childCtx.plan.indexOf(c))];
      if (child < 0) continue;
      n->children.push_back(child);
      const TilesetNode& cn = nodes[static_cast<std::size_t>(child)];
      // A parent is never more exact than what it replaces.
      n->geometricError = std::max(n->geometricError, cn.geometricError);
    }
}

}  // namespace

Status tilesetNodes(const std::vector<const RunContext*>& levelCtx, const std::vector<std::vector<TileResult>>& levels,
                    std::vector<TilesetNode>* nodes, int* root) {
  nodes->clear();
  std::vector<std::vector<int>> nodeOf(levels.size());  // node index by level and tile, -1: left out
  for (std::size_t L = 0; L < levels.size(); ++L) {
    const RunContext& lc = *levelCtx[L];
    nodeOf[L].assign(levels[L].size(), -1);
    const bool rootLevel = L + 1 == levels.size();
    for (std::size_t i = 0; i < levels[L].size(); ++i) {
      const TileResult& r = levels[L][i];
      if (!r.status.isOk() || r.files.empty()) continue;
      const TileKey k = lc.plan.keyOf(static_cast<int64_t>(i));
      if (!r.globe.placed)
        return Status::runtime("tileset.json: tile " + k.name() + " of level " + std::to_string(L) +
                               " has no place on the globe");
      TilesetNode n = levelNode(L, k, r);
      if (L > 0) addChildren(*levelCtx[L - 1], nodeOf[L - 1], k, *nodes, &n);
      if (r.trianglesOut <= 0 && n.children.empty() && !rootLevel) continue;
      nodeOf[L][i] = static_cast<int>(nodes->size());
      nodes->push_back(std::move(n));
    }
  }
  if (nodes->empty() || nodeOf.back().empty() || nodeOf.back()[0] < 0)
    return Status::runtime("tileset.json: the root tile was not built");
  *root = nodeOf.back()[0];
  return Status::ok();
}

}  // namespace landmesh
