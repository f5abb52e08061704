// 3D Tiles on the real Earth, checked without landmesh's own frame code: a
// 100 km x 10 km sloped plane in two CRSs is run to 3D Tiles; every vertex of
// every tile (its glb positions through the chain of transforms in
// tileset.json) is compared with the ECEF position PROJ itself gives for the
// vertex's (easting, northing, height); boxes hold their vertices and their
// children's boxes. The leaves' true (E, N, H) come from their OBJ twins
// (same vertex order); a parent's vertices, which have no twin, must lie on
// the plane inside the parent's core, found through PROJ's inverse.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <proj.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "glb_mesh.hpp"
#include "tileset_walk.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::distance;
using test::ProjToEcef;
using test::transformPoint;

// The plane: 25 m pixels, 4000 x 400, rising 2 m per km east and 4 m per km north.
constexpr int kW = 4000, kH = 400;
constexpr double kPixel = 25;
double planeHeight(double x, double y) { return 300 + 0.002 * x + 0.004 * y; }  // raster frame metres

void writePlane(const fs::path& path, double west, double north, const std::string& crs) {
  GDALAllRegister();
  GDALDataset* ds =
      GetGDALDriverManager()->GetDriverByName("GTiff")->Create(path.c_str(), kW, kH, 1, GDT_Float32, nullptr);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {west, kPixel, 0, north, 0, -kPixel};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  ASSERT_EQ(srs.SetFromUserInput(crs.c_str()), OGRERR_NONE);
  ds->SetSpatialRef(&srs);
  std::vector<float> z(static_cast<std::size_t>(kW) * kH);
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i)
      z[static_cast<std::size_t>(j) * kW + i] =
          static_cast<float>(planeHeight((i + 0.5) * kPixel, (kH - j - 0.5) * kPixel));
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, kW, kH, z.data(), kW, kH, GDT_Float32, 0, 0, nullptr),
            CE_None);
  GDALClose(ds);
}

std::vector<std::array<double, 3>> objVertices(const fs::path& obj) {
  std::vector<std::array<double, 3>> v;
  std::ifstream in(obj);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::array<double, 3> p{};
    std::sscanf(line.c_str(), "v %lf %lf %lf", &p[0], &p[1], &p[2]);
    v.push_back(p);
  }
  return v;
}

struct Placement {
  double worstLeaf = 0, worstParent = 0, worstBoxOvershoot = 0;
  int leaves = 0, parents = 0;
  std::size_t vertices = 0;
};

// Runs the plane at (west, south) in `fileCrs` (with `extra` options) and
// measures every tile against PROJ's transformation from `truthCrs`.
Placement measure(const std::string& name, const std::string& fileCrs, const std::string& truthCrs, double west,
                  double south, const std::string& extra) {
  Placement r;
  const fs::path dir = test::tempDir("globe_" + name);
  const fs::path dsm = dir / "plane.tif", out = dir / "out";
  writePlane(dsm, west, south + kH * kPixel, fileCrs);
  auto run = test::runLandmesh("run --quiet --tile-size 256 --overlap 4 --formats obj,3dtiles --dsm " + dsm.string() +
                               " --out " + out.string() + " " + extra);
  EXPECT_EQ(run.exitCode, 0) << run.err;
  if (run.exitCode != 0) return r;
  ProjToEcef proj(truthCrs);
  EXPECT_TRUE(proj.ok()) << truthCrs;
  const json tileset = json::parse(test::readText(out / "tileset.json"));
  const double leafMetres = 256 * kPixel;
  const std::vector<test::TilesetTile> tiles = test::walkTileset(tileset);
  for (const test::TilesetTile& t : tiles) {
    const json& b = (*t.node)["boundingVolume"]["box"];
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 3; ++k)
        if (k != a) EXPECT_EQ(b[3 + 3 * a + k].get<double>(), 0.0) << "boxes are aligned with their tile's frame";
    // The tile's box, through its transform, inside its parent's box.
    if (t.parent >= 0) {
      for (int k = 0; k < 8; ++k) {
        std::array<double, 3> corner{};
        for (int a = 0; a < 3; ++a)
          corner[a] = b[a].get<double>() + ((k >> a) & 1 ? 1 : -1) * b[3 + 4 * a].get<double>();
        r.worstBoxOvershoot =
            std::max(r.worstBoxOvershoot, test::boxOvershoot(*tiles[t.parent].node, transformPoint(t.local, corner)));
      }
    }
    if (t.uri.empty()) continue;
    test::GlbMesh glb;
    EXPECT_TRUE(test::readGlbMesh(test::readText(out / t.uri), &glb)) << t.uri;
    const bool leaf = t.uri.find("/lod") == std::string::npos;
    std::vector<std::array<double, 3>> truth;
    if (leaf) {
      truth = objVertices(out / (t.uri.substr(0, t.uri.size() - 4) + ".obj"));
      EXPECT_EQ(truth.size(), glb.positions.size()) << t.uri;
      ++r.leaves;
    } else {
      ++r.parents;
    }
    // The parent's core: lodL/R_C covers 2^L leaf tiles, rows from the north.
    int level = 0, row = 0, col = 0;
    if (!leaf) std::sscanf(t.uri.c_str(), "tiles/lod%d/%d_%d.glb", &level, &row, &col);
    const double size = leafMetres * (1 << level);
    const double cx0 = col * size, cx1 = std::min((col + 1) * size, kW * kPixel);
    const double cy1 = kH * kPixel - row * size, cy0 = std::max(cy1 - size, 0.0);
    for (std::size_t i = 0; i < glb.positions.size(); ++i) {
      const std::array<double, 3> inFrame = test::zUp(glb.positions[i]);
      r.worstBoxOvershoot = std::max(r.worstBoxOvershoot, test::boxOvershoot(*t.node, inFrame));
      const std::array<double, 3> ecef = transformPoint(t.toEcef, inFrame);
      if (leaf) {
        if (i >= truth.size()) break;
        const auto& v = truth[i];
        r.worstLeaf = std::max(r.worstLeaf, distance(ecef, proj.forward(west + v[0], south + v[1], v[2])));
      } else {
        // Where PROJ says the point is, and how far it is from the plane there.
        const std::array<double, 3> enh = proj.inverse(ecef);
        const double x = enh[0] - west, y = enh[1] - south;
        double off = std::abs(enh[2] - planeHeight(x, y));
        off = std::max(off, std::max({cx0 - x, x - cx1, cy0 - y, y - cy1, 0.0}));
        r.worstParent = std::max(r.worstParent, off);
      }
      ++r.vertices;
    }
  }
  std::printf("[ globe    ] %s: %d leaves, %d parents, %zu vertices; worst leaf vertex %.4f m, worst parent vertex "
              "%.4f m off the plane or its core, box overshoot %.1e m (PROJ: %s)\n",
              name.c_str(), r.leaves, r.parents, r.vertices, r.worstLeaf, r.worstParent, r.worstBoxOvershoot,
              proj.name().c_str());
  // report.json names the datum used.
  const json report = json::parse(test::readText(out / "report.json"));
  EXPECT_TRUE(report.contains("georeference")) << "report.json has no georeference";
  return r;
}

void expectPlaced(const Placement& r) {
  EXPECT_EQ(r.leaves, 32);  // 4000 x 400 px in tiles of 256: 16 x 2
  EXPECT_EQ(r.parents, 8 + 4 + 2 + 1);
  EXPECT_GT(r.vertices, 100u);
  EXPECT_LE(r.worstLeaf, 0.01);
  EXPECT_LE(r.worstParent, 0.01);
  EXPECT_LE(r.worstBoxOvershoot, 1e-6);  // double rounding of the transforms
}

// UTM 32N with EGM96 heights (the geoid ~48 m above the ellipsoid there),
// from the file's compound CRS.
TEST(GlobePlacement, UtmWithEgm96Over100Km) {
  expectPlaced(measure("utm_egm96", "EPSG:32632+5773", "EPSG:32632+5773", 450000, 5300000, ""));
}

// Lambert-93 with NGF-IGN69 heights when PROJ has IGN's grid, else with
// EGM96 given by --vertical-crs.
TEST(GlobePlacement, Lambert93Over100Km) {
  const bool ign = test::projGridInstalled("fr_ign_RAF18.tif") || test::projGridInstalled("fr_ign_RAF20.tif");
  if (ign) {
    expectPlaced(measure("lambert93_ngf", "EPSG:2154+5720", "EPSG:2154+5720", 700000, 6600000, ""));
  } else {
    std::printf("[ globe    ] no IGN geoid grid (fr_ign_RAF18/RAF20.tif) here: Lambert-93 with EGM96 heights\n");
    expectPlaced(
        measure("lambert93_egm96", "EPSG:2154", "EPSG:2154+5773", 700000, 6600000, "--vertical-crs EPSG:5773"));
  }
}

// A real sample, every leaf vertex (its OBJ twin's E, N, H) against PROJ's
// ECEF from `truthCrs`; returns the worst distance (metres), or -1 when the
// run failed. `report` gets report.json.
double placeRealSample(const std::string& name, const std::string& dsm, const std::string& options,
                       const std::string& truthCrs, json* report) {
  const fs::path out = test::tempDir("globe_" + name);
  auto run = test::runLandmesh("run --quiet --tile-size 256 --overlap 4 --formats obj,3dtiles --dsm " + dsm + " --out " +
                               out.string() + " " + options);
  EXPECT_EQ(run.exitCode, 0) << run.err;
  if (run.exitCode != 0) return -1;
  *report = json::parse(test::readText(out / "report.json"));
  const double x0 = (*report)["origin"][0], y0 = (*report)["origin"][1];
  ProjToEcef proj(truthCrs);
  double worst = 0;
  std::size_t n = 0;
  const json tileset = json::parse(test::readText(out / "tileset.json"));
  for (const test::TilesetTile& t : test::walkTileset(tileset)) {
    if (t.uri.empty() || t.uri.find("/lod") != std::string::npos) continue;
    test::GlbMesh glb;
    EXPECT_TRUE(test::readGlbMesh(test::readText(out / t.uri), &glb));
    const auto truth = objVertices(out / (t.uri.substr(0, t.uri.size() - 4) + ".obj"));
    EXPECT_EQ(truth.size(), glb.positions.size()) << t.uri;
    for (std::size_t i = 0; i < glb.positions.size() && i < truth.size(); ++i) {
      const auto ecef = transformPoint(t.toEcef, test::zUp(glb.positions[i]));
      worst = std::max(worst, distance(ecef, proj.forward(x0 + truth[i][0], y0 + truth[i][1], truth[i][2])));
      EXPECT_LE(test::boxOvershoot(*t.node, test::zUp(glb.positions[i])), 0.0) << t.uri;
      ++n;
    }
  }
  std::printf("[ globe    ] %s: %zu leaf vertices, worst %.4f m from PROJ (%s)\n", name.c_str(), n, worst,
              proj.name().c_str());
  return worst;
}

// Bresse (Lambert-93, NGF-IGN69 heights, the file naming only Lambert-93):
// with IGN's geoid grid, --vertical-crs EPSG:5720 puts it at its true
// ellipsoidal height; without the grid that run is refused naming the grid,
// and the default takes the heights as ellipsoidal, saying so.
TEST(GlobePlacement, BresseAtItsPlace) {
  LANDMESH_REQUIRE_SHARED(dsm, "ign-bresse-village/dsm_050cm_holes.tif");
  json report;
  if (test::projGridInstalled("fr_ign_RAF18.tif") || test::projGridInstalled("fr_ign_RAF20.tif")) {
    EXPECT_LE(placeRealSample("bresse_ngf", dsm, "--vertical-crs EPSG:5720", "EPSG:2154+5720", &report), 0.01);
    EXPECT_EQ(report["georeference"]["vertical_crs"], "EPSG:5720 (NGF-IGN69 height)");
  } else {
    auto refused = test::runLandmesh("run --quiet --formats 3dtiles --vertical-crs EPSG:5720 --dsm " + dsm + " --out " +
                                     test::tempDir("globe_bresse_refused").string());
    EXPECT_EQ(refused.exitCode, 2);
    EXPECT_EQ(refused.err.rfind("landmesh: --vertical-crs EPSG:5720: its heights (EPSG:5720 (NGF-IGN69 height)) need "
                                "PROJ's grid fr_ign_RAF",
                                0),
              0u)
        << refused.err;
    EXPECT_NE(refused.err.find("projsync --file fr_ign_RAF"), std::string::npos) << refused.err;
    EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  }
  EXPECT_LE(placeRealSample("bresse_ellipsoidal", dsm, "", "EPSG:2154", &report), 0.01);
  EXPECT_EQ(report["georeference"]["vertical_crs"], "ellipsoidal");
  EXPECT_EQ(report["georeference"]["vertical_crs_from"], "assumed");
  // Without --quiet, the assumption is said on stderr, once.
  auto noted = test::runLandmesh("run --formats 3dtiles --dsm " + dsm + " --out " +
                                 test::tempDir("globe_bresse_note").string());
  EXPECT_EQ(noted.exitCode, 0) << noted.err;
  EXPECT_NE(noted.err.find("landmesh: note: --dsm " + dsm + " names no vertical CRS; 3D Tiles take its heights as "
                           "ellipsoidal"),
            std::string::npos)
      << noted.err;
}

// AHN (RD New + NAP, a compound CRS): NAP needs the Dutch geoid grid, which
// Debian's proj-data lacks. Without it: exit 2, one line naming the grid
// and how to get it; with it (PROJ_DATA), at its true place.
TEST(GlobePlacement, AhnNeedsTheDutchGeoidGrid) {
  LANDMESH_REQUIRE_SHARED(dsm, "ahn-lidar-crop/dsm_050cm.tif");
  if (!test::projGridInstalled("nl_nsgi_nlgeo2018.tif")) {
    const fs::path out = test::tempDir("globe_ahn_refused");
    auto r = test::runLandmesh("run --quiet --formats obj,3dtiles --dsm " + dsm + " --out " + out.string());
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(r.err, "landmesh: --dsm " + dsm +
                         ": its heights (EPSG:5709 (NAP height)) need PROJ's grid nl_nsgi_nlgeo2018.tif, which is not "
                         "installed (get it with projsync --file nl_nsgi_nlgeo2018.tif, or put it in a folder listed in "
                         "PROJ_DATA)\n");
    EXPECT_FALSE(fs::exists(out / "tiles")) << "refused before any work";
    std::printf("[ globe    ] nl_nsgi_nlgeo2018.tif is not installed here: the refusal is checked, not the placement\n");
    return;
  }
  json report;
  EXPECT_LE(placeRealSample("ahn_nap", dsm, "", "EPSG:28992+5709", &report), 0.01);
  EXPECT_EQ(report["georeference"]["vertical_crs"], "EPSG:5709 (NAP height)");
  EXPECT_EQ(report["georeference"]["vertical_crs_from"], "crs");
}

// No CRS, no globe: refused before any work, saying how to give one;
// --crs gives one. Bad --crs / --vertical-crs values: one line, exit 2,
// whatever the formats.
TEST(GlobePlacement, NoCrsNoGlobe) {
  const fs::path dir = test::tempDir("globe_no_crs");
  const fs::path dsm = dir / "nocrs.tif";
  {
    GDALAllRegister();
    GDALDataset* ds =
        GetGDALDriverManager()->GetDriverByName("GTiff")->Create(dsm.c_str(), 64, 48, 1, GDT_Float32, nullptr);
    double gt[6] = {450000, 1, 0, 5301000, 0, -1};
    ds->SetGeoTransform(gt);
    std::vector<float> z(64 * 48);
    for (int i = 0; i < 64 * 48; ++i) z[i] = 100.0f + float(i % 64) * 0.1f;
    EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 64, 48, z.data(), 64, 48, GDT_Float32, 0, 0, nullptr),
              CE_None);
    GDALClose(ds);
  }
  auto r = test::runLandmesh("run --quiet --formats 3dtiles --dsm " + dsm.string() + " --out " + (dir / "a").string());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.err, "landmesh: --dsm " + dsm.string() + ": has no CRS; 3D Tiles need one (gdal_edit.py -a_srs EPSG:N " +
                       dsm.string() + ", or --crs EPSG:N)\n");
  EXPECT_FALSE(fs::exists(dir / "a" / "tiles"));
  // OBJ and VRML need none.
  EXPECT_EQ(test::runLandmesh("run --quiet --dsm " + dsm.string() + " --out " + (dir / "b").string()).exitCode, 0);
  // --crs gives one; the tiles land where PROJ puts UTM 32N + EGM96.
  r = test::runLandmesh("run --quiet --formats obj,3dtiles --crs EPSG:32632+5773 --dsm " + dsm.string() + " --out " +
                        (dir / "c").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json report = json::parse(test::readText(dir / "c" / "report.json"));
  EXPECT_EQ(report["options"]["crs"], "EPSG:32632+5773");
  EXPECT_EQ(report["georeference"]["vertical_crs"], "EPSG:5773 (EGM96 height)");
  const json tileset = json::parse(test::readText(dir / "c" / "tileset.json"));
  const auto tiles = test::walkTileset(tileset);
  ASSERT_EQ(tiles.size(), 1u);
  test::GlbMesh glb;
  ASSERT_TRUE(test::readGlbMesh(test::readText(dir / "c" / tiles[0].uri), &glb));
  const auto truth = objVertices(dir / "c" / "tiles" / "0_0.obj");
  ASSERT_EQ(truth.size(), glb.positions.size());
  ProjToEcef proj("EPSG:32632+5773");
  for (std::size_t i = 0; i < truth.size(); ++i)
    EXPECT_LT(distance(transformPoint(tiles[0].toEcef, test::zUp(glb.positions[i])),
                       proj.forward(450000 + truth[i][0], 5300952 + truth[i][1], truth[i][2])),
              0.01);
  for (const std::string& bad : {"--crs EPSG:999999", "--crs EPSG:4326", "--vertical-crs EPSG:2154",
                                 "--vertical-crs nonsense"}) {
    SCOPED_TRACE(bad);
    for (const std::string formats : {"obj", "3dtiles"}) {
      r = test::runLandmesh("run --quiet --formats " + formats + " " + bad + " --dsm " + dsm.string() + " --out " +
                            (dir / "d").string());
      EXPECT_EQ(r.exitCode, 2);
      EXPECT_EQ(r.err.rfind("landmesh: " + bad + ": ", 0), 0u) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
  }
}

}  // namespace
}  // namespace landmesh
