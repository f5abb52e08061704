#include "landmesh/io/tileset_writer.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace landmesh {
namespace {

struct Box {
  bool valid = false;
  Vec3 lo, hi;
  void add(const Vec3& p) {
    if (!valid) {
      lo = hi = p;
      valid = true;
      return;
    }
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
};

// The node's JSON (its subtree) and its final box in its own frame.
nlohmann::json nodeJson(const std::vector<TilesetNode>& nodes, int index, const LocalFrame* parent, Box* boxOut) {
  const TilesetNode& n = nodes[static_cast<std::size_t>(index)];
  Box box;
  if (n.hasContentBox) {
    const double m = n.positionError + kTilesetBoxSlack;
    box.add({n.lo.x - m, n.lo.y - m, n.lo.z - m});
    box.add({n.hi.x + m, n.hi.y + m, n.hi.z + m});
  }
  nlohmann::json children = nlohmann::json::array();
  for (int c : n.children) {
    Box childBox;
    children.push_back(nodeJson(nodes, c, &n.frame, &childBox));
    if (!childBox.valid) continue;
    // The child's box corners, through ECEF, in this frame.
    const LocalFrame& cf = nodes[static_cast<std::size_t>(c)].frame;
    for (int k = 0; k < 8; ++k) {
      const Vec3 corner{k & 1 ? childBox.hi.x : childBox.lo.x, k & 2 ? childBox.hi.y : childBox.lo.y,
                        k & 4 ? childBox.hi.z : childBox.lo.z};
      box.add(toLocal(n.frame, toEcef(cf, corner)));
    }
  }
  if (!box.valid) {
    box.add({-kTilesetBoxSlack, -kTilesetBoxSlack, -kTilesetBoxSlack});
    box.add({kTilesetBoxSlack, kTilesetBoxSlack, kTilesetBoxSlack});
  }
  const double cx = (box.lo.x + box.hi.x) / 2, cy = (box.lo.y + box.hi.y) / 2, cz = (box.lo.z + box.hi.z) / 2;
  const double hx = (box.hi.x - box.lo.x) / 2, hy = (box.hi.y - box.lo.y) / 2, hz = (box.hi.z - box.lo.z) / 2;
  nlohmann::json j = {{"boundingVolume", {{"box", {cx, cy, cz, hx, 0, 0, 0, hy, 0, 0, 0, hz}}}},
                      {"geometricError", n.geometricError},
                      {"refine", "REPLACE"},
                      {"transform", parent ? relativeTransform(*parent, n.frame) : frameToEcef(n.frame)}};
  if (!n.uri.empty()) j["content"] = {{"uri", n.uri}};
  if (!children.empty()) j["children"] = std::move(children);
  *boxOut = box;
  return j;
}

}  // namespace

std::string formatTileset(const std::vector<TilesetNode>& nodes, int root) {
  Box rootBox;
  nlohmann::json rootJson = nodeJson(nodes, root, nullptr, &rootBox);
  const double top = nodes[static_cast<std::size_t>(root)].geometricError;
  nlohmann::json tileset = {{"asset", {{"version", "1.1"}, {"generator", "landmesh " LANDMESH_VERSION}}},
                            {"geometricError", std::max(top * 2.0, 1.0)},
                            {"root", rootJson}};
  return tileset.dump(1) + "\n";
}

}  // namespace landmesh
