// 3D Tiles output: a quadtree up to one root, georeferenced at the DSM's
// real place, bounding volumes that contain their content. (Placement to
// the centimetre over 100 km: globe_placement_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <set>
#include <map>
#include <filesystem>
#include <cstring>
#include <functional>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <nlohmann/json.hpp>

#include "glb_mesh.hpp"
#include "tileset_walk.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {

using nlohmann::json;

TEST(Tileset, BresseTilesetIsAGeoreferencedQuadtree) {
  LANDMESH_REQUIRE_SHARED(dsm, "ign-bresse-village/dsm_050cm_holes.tif");
  LANDMESH_REQUIRE_SHARED(ortho, "ign-bresse-village/ortho_rgb_050cm_filled.tif");
  auto out = test::tempDir("tileset_bresse");
  auto r = test::runLandmesh("run --quiet --tile-size 32 --overlap 2 --formats obj,3dtiles --dsm " + dsm + " --ortho " +
                             ortho + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json t = json::parse(test::readText(out / "tileset.json"));
  EXPECT_EQ(t["asset"]["version"], "1.1");
  const json& root = t["root"];
  // Root transform: east-north-up at the root tile's centre, near Bresse
  // (Lambert-93 x ~ 870 km, y ~ 6617 km: about 5.3 E, 46.6 N).
  const json& m = root["transform"];
  ASSERT_EQ(m.size(), 16u);
  const double x = m[12], y = m[13], z = m[14];
  const double lon = std::atan2(y, x) * 180 / M_PI, lat = std::atan2(z, std::hypot(x, y)) * 180 / M_PI;
  EXPECT_NEAR(std::sqrt(x * x + y * y + z * z), 6.367e6, 2e4);
  EXPECT_NEAR(lon, 5.3, 0.6);
  EXPECT_NEAR(lat, 46.5, 0.6);
  // Up axis is the ellipsoid normal there: nearly radial.
  const double ux = m[8], uy = m[9], uz = m[10];
  EXPECT_GT((ux * x + uy * y + uz * z) / std::sqrt(x * x + y * y + z * z), 0.99);
  // Quadtree: 7 x 4 leaves (200 x 126 px, 32 px tiles) -> 4 x 2 -> 2 x 1 -> 1.
  int leaves = 0, maxDepth = 0;
  std::function<void(const json&, int, double)> walk = [&](const json& n, int depth, double parentError) {
    maxDepth = std::max(maxDepth, depth);
    const std::string uri = n["content"]["uri"];
    EXPECT_TRUE(std::filesystem::exists(out / uri)) << uri;
    EXPECT_LE(n["geometricError"].get<double>(), parentError + 1e-12);
    const json& box = n["boundingVolume"]["box"];
    ASSERT_EQ(box.size(), 12u);
    if (!n.contains("children")) {
      ++leaves;
      EXPECT_EQ(n["geometricError"].get<double>(), 0.0);
      // Every vertex of the leaf lies inside the box (both in the tile's frame).
      test::GlbMesh glb;
      EXPECT_TRUE(test::readGlbMesh(test::readText(out / uri), &glb)) << uri;
      EXPECT_FALSE(glb.positions.empty()) << uri;
      for (const auto& p : glb.positions) EXPECT_LE(test::boxOvershoot(n, test::zUp(p)), 0.0) << uri;
      return;
    }
    EXPECT_LE(n["children"].size(), 4u);
    EXPECT_GT(n["geometricError"].get<double>(), 0.0);
    for (const json& c : n["children"]) walk(c, depth + 1, n["geometricError"].get<double>());
  };
  walk(root, 0, t["geometricError"].get<double>());
  EXPECT_EQ(leaves, 28);
  EXPECT_EQ(maxDepth, 3);
  EXPECT_TRUE(std::filesystem::exists(out / "tiles" / "lod3" / "0_0.glb"));
}

// --glb-compression: every glb of every level declares (and requires) the
// extensions asked for; none by default.
TEST(Tileset, GlbCompressionOptionReachesEveryTile) {
  LANDMESH_REQUIRE_SHARED(dsm, "ign-bresse-village/dsm_050cm_holes.tif");
  auto extensionsOf = [](const std::filesystem::path& glb) {
    const std::string bytes = test::readText(glb);
    // GLB: 12-byte header, then the JSON chunk (length, type, text).
    uint32_t len = 0;
    std::memcpy(&len, bytes.data() + 12, 4);
    const json j = json::parse(bytes.substr(20, len));
    std::set<std::string> ext;
    if (j.contains("extensionsRequired"))
      for (const auto& e : j["extensionsRequired"]) ext.insert(e.get<std::string>());
    return ext;
  };
  for (const std::string mode : {"none", "quantize", "quantize,meshopt"}) {
    SCOPED_TRACE(mode);
    auto out = test::tempDir("glb_compression");
    auto r = test::runLandmesh("run --quiet --tile-size 64 --overlap 4 --formats 3dtiles --glb-compression " + mode +
                               " --dsm " + dsm + " --out " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::set<std::string> want;
    if (mode != "none") want.insert("KHR_mesh_quantization");
    if (mode == "quantize,meshopt") want.insert("EXT_meshopt_compression");
    int glbs = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(out / "tiles"))
      if (e.path().extension() == ".glb") {
        EXPECT_EQ(extensionsOf(e.path()), want) << e.path();
        ++glbs;
      }
    EXPECT_GT(glbs, 4);
    EXPECT_EQ(json::parse(test::readText(out / "report.json"))["options"]["glb_compression"], mode);
  }
}


// The parent levels, read back from their glb: seen from above no triangle
// is flipped or flat, every vertex lies in its tile's bounding box, and the
// parents of one level are watertight between them (every edge of a
// parent's border inside the raster is an edge of the neighbour's border),
// as the leaves are.
void expectWatertightParentLevels(const std::string& dsm, const std::string& ortho, const std::string& method) {
  SCOPED_TRACE(method);
  auto out = test::tempDir("tileset_levels_" + method);
  auto r = test::runLandmesh("run --quiet --tile-size 32 --overlap 2 --formats 3dtiles --simplify-method " + method +
                             " --dsm " + dsm + " --ortho " + ortho + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json t = json::parse(test::readText(out / "tileset.json"));
  const json report = json::parse(test::readText(out / "report.json"));
  const double x0 = report["origin"][0], y0 = report["origin"][1];
  // Each tile by content uri; its glb positions go to ECEF through the
  // tileset's transforms, then to the raster frame through PROJ (the DSM
  // names no vertical CRS: heights ellipsoidal), where the seams are lines.
  std::map<std::string, test::TilesetTile> tiles;
  for (const test::TilesetTile& tile : test::walkTileset(t)) tiles[tile.uri] = tile;
  const test::ProjToEcef proj("EPSG:2154");
  ASSERT_TRUE(proj.ok());
  for (int level = 1; level <= 3; ++level) {
    struct Edge {
      std::array<double, 3> a, b;
      int tile;
    };
    std::vector<Edge> border;
    int tile = 0;
    for (const auto& e : std::filesystem::directory_iterator(out / "tiles" / ("lod" + std::to_string(level)))) {
      if (e.path().extension() != ".glb") continue;
      const std::string uri = "tiles/lod" + std::to_string(level) + "/" + e.path().filename().string();
      test::GlbMesh m;
      ASSERT_TRUE(test::readGlbMesh(test::readText(e.path()), &m)) << uri;
      ASSERT_TRUE(tiles.count(uri)) << uri;
      const test::TilesetTile& placed = tiles[uri];
      for (const auto& g : m.positions) EXPECT_LE(test::boxOvershoot(*placed.node, test::zUp(g)), 0.0) << uri;
      // The raster frame, y-up as before: (E - x0, height, -(N - y0)).
      for (auto& g : m.positions) {
        const auto enh = proj.inverse(test::transformPoint(placed.toEcef, test::zUp(g)));
        g = {enh[0] - x0, enh[2], -(enh[1] - y0)};
      }
      std::map<std::pair<uint32_t, uint32_t>, int> directed;
      for (const auto& tri : m.triangles) {
        const auto &p = m.positions[tri[0]], &q = m.positions[tri[1]], &s = m.positions[tri[2]];
        // Counter-clockwise seen from above in (E, N) = (x, -z).
        const double area2 = (q[0] - p[0]) * (-(s[2] - p[2])) - (-(q[2] - p[2])) * (s[0] - p[0]);
        EXPECT_GT(area2, 0.0) << uri;
        for (int k = 0; k < 3; ++k) directed[{tri[k], tri[(k + 1) % 3]}]++;
      }
      for (const auto& [ab, n] : directed)
        if (!directed.count({ab.second, ab.first})) border.push_back({m.positions[ab.first], m.positions[ab.second], tile});
      ++tile;
    }
    ASSERT_GT(tile, 0);
    auto same = [](const std::array<double, 3>& p, const std::array<double, 3>& q) {
      return std::abs(p[0] - q[0]) < 1e-3 && std::abs(p[1] - q[1]) < 1e-3 && std::abs(p[2] - q[2]) < 1e-3;
    };
    // Lines between parents of this level (Bresse: 200 x 126 pixels of
    // 0.5 m, leaves of 32 pixels): x = k * 16 m * 2^L, y = 63 m - k * 16 m * 2^L.
    const double step = 16.0 * (1 << level);
    auto onLine = [&](double v) { return v > 1e-3 && std::abs(v / step - std::round(v / step)) * step < 1e-3; };
    int shared = 0, crack = 0;
    for (const Edge& e : border) {
      bool matched = false;
      for (const Edge& f : border) matched = matched || (f.tile != e.tile && same(e.a, f.b) && same(e.b, f.a));
      shared += matched;
      const bool between = (onLine(e.a[0]) && e.a[0] < 100 - 1e-3 && std::abs(e.a[0] - e.b[0]) < 1e-3) ||
                           (onLine(63 + e.a[2]) && 63 + e.a[2] < 63 - 1e-3 && std::abs(e.a[2] - e.b[2]) < 1e-3);
      if (between && !matched) ++crack;
    }
    EXPECT_EQ(crack, 0) << "level " << level;
    if (level < 3) EXPECT_GT(shared, 0) << "level " << level;
  }
}

// Both simplification methods (with greedy leaves the parents still use
// qem, their borders locked).
TEST(Tileset, ParentLevelsAreWatertightHeightFieldsInsideTheirBoxes) {
  LANDMESH_REQUIRE_SHARED(dsm, "ign-bresse-village/dsm_050cm_holes.tif");
  LANDMESH_REQUIRE_SHARED(ortho, "ign-bresse-village/ortho_rgb_050cm_filled.tif");
  expectWatertightParentLevels(dsm, ortho, "qem");
  expectWatertightParentLevels(dsm, ortho, "greedy");
}

TEST(Tileset, EmptyTilesAreLeftOutOfTheTree) {
  // The west half of the DSM is nodata: its leaves (and the parents over
  // nothing but them) have no triangle, and viewers should not fetch them.
  // Their .glb files are still written (the output layout), but the tree
  // holds only tiles with content, or parents of such tiles.
  auto dir = test::tempDir("tileset_half_empty");
  const std::string dsm = (dir / "half.tif").string();
  {
    GDALAllRegister();
    GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(dsm.c_str(), 96, 64, 1, GDT_Float32, nullptr);
    double gt[6] = {870000, 0.5, 0, 6617000, 0, -0.5};
    ds->SetGeoTransform(gt);
    OGRSpatialReference srs;
    srs.importFromEPSG(2154);
    ds->SetSpatialRef(&srs);
    std::vector<float> z(96 * 64);
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 96; ++i) z[j * 96 + i] = i < 48 ? -9999.0f : float(200 + 0.3 * i + ((i * j) % 7) * 0.4);
    ds->GetRasterBand(1)->SetNoDataValue(-9999);
    EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 96, 64, z.data(), 96, 64, GDT_Float32, 0, 0, nullptr), CE_None);
    GDALClose(ds);
  }
  auto out = test::tempDir("tileset_half_empty_out");
  auto r = test::runLandmesh("run --quiet --tile-size 16 --overlap 2 --formats 3dtiles --dsm " + dsm + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out / "tiles" / "0_0.glb"));  // empty, but written
  const json t = json::parse(test::readText(out / "tileset.json"));
  int leaves = 0;
  std::function<void(const json&)> walk = [&](const json& n) {
    const bool hasContent = n.contains("content");
    if (hasContent) {
      test::GlbMesh mesh;
      ASSERT_TRUE(test::readGlbMesh(test::readText(out / n["content"]["uri"].get<std::string>()), &mesh));
      EXPECT_FALSE(mesh.triangles.empty()) << n["content"]["uri"];
    }
    if (!n.contains("children")) {
      EXPECT_TRUE(hasContent) << "a leaf without content";
      ++leaves;
      return;
    }
    for (const json& c : n["children"]) walk(c);
  };
  walk(t["root"]);
  EXPECT_EQ(leaves, 3 * 4) << "the east half's 3 x 4 leaves";
}

}  // namespace
}  // namespace landmesh
