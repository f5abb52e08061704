// Reads a tileset.json the way a 3D Tiles viewer does (tests only): every
// tile with the product of the transforms from the root down, so its
// content's positions can be taken to ECEF without landmesh's frame code;
// and PROJ's own transformation from a CRS to ECEF, to compare with.
#pragma once

#include <proj.h>

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace landmesh::test {

using M4 = std::array<double, 16>;  // column-major, as 3D Tiles
inline constexpr M4 kIdentity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

inline M4 multiply(const M4& a, const M4& b) {
  M4 c{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[4 * k + row] * b[4 * col + k];
      c[4 * col + row] = s;
    }
  return c;
}

inline std::array<double, 3> transformPoint(const M4& m, const std::array<double, 3>& p) {
  return {m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12], m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13],
          m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]};
}

// A glb position (glTF y-up) in its tile's frame (3D Tiles z-up).
inline std::array<double, 3> zUp(const std::array<double, 3>& g) { return {g[0], -g[2], g[1]}; }

inline double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

struct TilesetTile {
  const nlohmann::json* node = nullptr;
  std::string uri;  // "" without content
  M4 toEcef{};      // the product of the transforms from the root down to this tile's own
  M4 local{};       // this tile's own transform (to its parent's frame)
  bool leaf = false;
  int depth = 0;
  int parent = -1;  // index in the walk's list
};

// Every tile, parents before their children (pointing into `tileset`,
// which must outlive the list).
inline std::vector<TilesetTile> walkTileset(const nlohmann::json& tileset) {
  std::vector<TilesetTile> tiles;
  std::function<void(const nlohmann::json&, const M4&, int, int)> walk = [&](const nlohmann::json& n, const M4& above,
                                                                             int depth, int parent) {
    TilesetTile t;
    t.node = &n;
    t.uri = n.contains("content") ? n["content"]["uri"].get<std::string>() : "";
    t.local = n.contains("transform") ? n["transform"].get<M4>() : kIdentity;
    t.toEcef = multiply(above, t.local);
    t.leaf = !n.contains("children") || n["children"].empty();
    t.depth = depth;
    t.parent = parent;
    const int self = static_cast<int>(tiles.size());
    tiles.push_back(t);
    if (!n.contains("children")) return;
    for (const nlohmann::json& c : n["children"]) walk(c, tiles[self].toEcef, depth + 1, self);
  };
  walk(tileset["root"], kIdentity, 0, -1);
  return tiles;
}

// How far p lies outside the tile's box (negative inside), the box's half
// axes being along its frame's axes (landmesh's boxes are).
inline double boxOvershoot(const nlohmann::json& tile, const std::array<double, 3>& p) {
  const nlohmann::json& b = tile["boundingVolume"]["box"];
  double worst = -1e300;
  for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(p[a] - b[a].get<double>()) - b[3 + 4 * a].get<double>());
  return worst;
}

// PROJ's own transformation from `crs` to ECEF WGS 84, easting first: what
// proj_create_crs_to_crs picks for the CRS (for a 2D CRS, heights are
// ellipsoidal).
class ProjToEcef {
 public:
  explicit ProjToEcef(const std::string& crs) {
    ctx_ = proj_context_create();
    proj_log_level(ctx_, PJ_LOG_NONE);
    PJ* op = proj_create_crs_to_crs(ctx_, crs.c_str(), "EPSG:4978", nullptr);
    if (op) op_ = proj_normalize_for_visualization(ctx_, op);
    proj_destroy(op);
  }
  ~ProjToEcef() {
    proj_destroy(op_);
    proj_context_destroy(ctx_);
  }
  ProjToEcef(const ProjToEcef&) = delete;
  ProjToEcef& operator=(const ProjToEcef&) = delete;
  bool ok() const { return op_ != nullptr; }
  std::string name() const { return op_ ? proj_get_name(op_) : ""; }
  std::array<double, 3> forward(double e, double n, double h) const {
    const PJ_COORD c = proj_trans(op_, PJ_FWD, proj_coord(e, n, h, 0));
    return {c.xyz.x, c.xyz.y, c.xyz.z};
  }
  // (E, N, H) of an ECEF point.
  std::array<double, 3> inverse(const std::array<double, 3>& p) const {
    const PJ_COORD c = proj_trans(op_, PJ_INV, proj_coord(p[0], p[1], p[2], 0));
    return {c.xyz.x, c.xyz.y, c.xyz.z};
  }

 private:
  PJ_CONTEXT* ctx_ = nullptr;
  PJ* op_ = nullptr;
};

// Whether PROJ finds the grid `name` (in PROJ_DATA or its default folder).
inline bool projGridInstalled(const char* name) { return proj_grid_info(name).filename[0] != '\0'; }

}  // namespace landmesh::test
