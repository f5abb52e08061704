#include "landmesh/io/tileset_writer.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace landmesh {
namespace {

nlohmann::json nodeJson(const std::vector<TilesetNode>& nodes, int index) {
  const TilesetNode& n = nodes[static_cast<std::size_t>(index)];
  const double cx = (n.ground.xmin + n.ground.xmax) / 2, cy = (n.ground.ymin + n.ground.ymax) / 2;
  const double hx = (n.ground.xmax - n.ground.xmin) / 2, hy = (n.ground.ymax - n.ground.ymin) / 2;
  // A little vertical margin: the glb stores float32 positions.
  const double cz = (n.zmin + n.zmax) / 2, hz = std::max(0.01, (n.zmax - n.zmin) / 2 + 0.01);
  nlohmann::json j = {{"boundingVolume", {{"box", {cx, cy, cz, hx, 0, 0, 0, hy, 0, 0, 0, hz}}}},
                      {"geometricError", n.geometricError},
                      {"refine", "REPLACE"}};
  if (!n.uri.empty()) j["content"] = {{"uri", n.uri}};
  if (!n.children.empty()) {
    j["children"] = nlohmann::json::array();
    for (int c : n.children) j["children"].push_back(nodeJson(nodes, c));
  }
  return j;
}

}  // namespace

std::string formatTileset(const std::vector<TilesetNode>& nodes, int root, const std::array<double, 16>& transform) {
  nlohmann::json rootJson = nodeJson(nodes, root);
  rootJson["transform"] = transform;
  const double top = nodes[static_cast<std::size_t>(root)].geometricError;
  nlohmann::json tileset = {{"asset", {{"version", "1.1"}, {"generator", "landmesh " LANDMESH_VERSION}}},
                            {"geometricError", std::max(top * 2.0, 1.0)},
                            {"root", rootJson}};
  return tileset.dump(1) + "\n";
}

}  // namespace landmesh
