// End-to-end runs of the landmesh binary on the shipped real data
// (../shared/data, skipped when absent) and on synthetic inputs, checked
// with the project's own evaluator (src/eval).
#include <tuple>

#include <gdal_priv.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <nlohmann/json.hpp>

#include "landmesh/eval/run_evaluator.hpp"
#include "landmesh/synth/town_generator.hpp"
#include "landmesh/texture/texture_tile.hpp"
#include "test_support.hpp"
#include "town_scene.hpp"

namespace landmesh {
namespace {

const char* kBresseDsm = "ign-bresse-village/dsm_050cm_holes.tif";
const char* kBresseOrtho = "ign-bresse-village/ortho_rgb_050cm_filled.tif";

EvalReport evaluate(const std::filesystem::path& out, const std::string& dsm, const std::string& ortho) {
  EvalOptions o;
  o.outDir = out.string();
  o.dsmPath = dsm;
  o.orthoPath = ortho;
  EvalReport r;
  Status s = evaluateRun(o, &r);
  EXPECT_TRUE(s.isOk()) << s.message();
  return r;
}

void expectWatertightHeightField(const EvalReport& r) {
  EXPECT_EQ(r.cracks, 0);
  EXPECT_EQ(r.tJunctions, 0);
  EXPECT_EQ(r.nonManifoldEdges, 0);
  EXPECT_EQ(r.misorientedEdges, 0);
  EXPECT_EQ(r.flipped, 0);
  EXPECT_EQ(r.degenerate, 0);
  EXPECT_EQ(r.nodataTouching, 0);
  EXPECT_EQ(r.missingTiles, 0);
  // Every valid pixel with valid neighbours is covered exactly once.
  EXPECT_GT(r.interiorPixels, 0);
  EXPECT_EQ(r.coveredOnce, r.interiorPixels);
  EXPECT_EQ(r.uncovered, 0);
  EXPECT_EQ(r.coveredTwice, 0);
  EXPECT_EQ(r.overlapOther, 0);
}

TEST(RunEndToEnd, BresseGridMeshIsWatertightTexturedAndExact) {
  LANDMESH_REQUIRE_SHARED(dsm, kBresseDsm);
  LANDMESH_REQUIRE_SHARED(ortho, kBresseOrtho);
  auto out = test::tempDir("bresse_grid");
  auto r = test::runLandmesh("run --quiet --no-simplify --tile-size 64 --overlap 4 --dsm " + dsm + " --ortho " +
                             ortho + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EvalReport e = evaluate(out, dsm, ortho);
  expectWatertightHeightField(e);
  EXPECT_EQ(e.tiles, 8);
  EXPECT_LT(e.maxError, 1e-4);  // the grid itself, up to the writer's 0.1 mm
  EXPECT_LT(e.textureMeanAbs, 8.0);
  EXPECT_LT(e.textureWorstTileMeanAbs, 10.0);
}

// preview.png: the textured tiles seen from above, on the raster's extent:
// where it is not black (nodata) it shows the orthophoto.
void expectPreviewShowsBresseOrtho(const std::filesystem::path& out, const std::string& ortho) {
  GDALAllRegister();
  auto read = [](const std::string& path, int w, int h, std::vector<uint8_t>* rgb) {
    GDALDatasetH ds = GDALOpen(path.c_str(), GA_ReadOnly);
    if (!ds || GDALGetRasterCount(ds) < 3) return false;
    if (w == 0) w = GDALGetRasterXSize(ds), h = GDALGetRasterYSize(ds);
    rgb->assign(std::size_t(w) * h * 3, 0);
    int bands[3] = {1, 2, 3};
    const bool ok = GDALDatasetRasterIO(ds, GF_Read, 0, 0, GDALGetRasterXSize(ds), GDALGetRasterYSize(ds), rgb->data(),
                                        w, h, GDT_Byte, 3, bands, 3, 3 * w, 1) == CE_None;
    GDALClose(ds);
    return ok;
  };
  GDALDatasetH p = GDALOpen((out / "preview.png").string().c_str(), GA_ReadOnly);
  ASSERT_NE(p, nullptr);
  const int w = GDALGetRasterXSize(p), h = GDALGetRasterYSize(p);
  GDALClose(p);
  // Bresse: 200 x 126 pixels of 0.5 m; the preview keeps that aspect.
  EXPECT_NEAR(double(w) / h, 200.0 / 126.0, 0.02);
  std::vector<uint8_t> shown, photo;
  ASSERT_TRUE(read((out / "preview.png").string(), 0, 0, &shown));
  ASSERT_TRUE(read(ortho, w, h, &photo));
  int64_t lit = 0;
  double diff = 0;
  for (std::size_t k = 0; k < shown.size(); k += 3) {
    if (shown[k] + shown[k + 1] + shown[k + 2] == 0) continue;
    ++lit;
    for (int c = 0; c < 3; ++c) diff += std::abs(int(shown[k + c]) - int(photo[k + c]));
  }
  EXPECT_GT(lit, int64_t(w) * h * 3 / 4) << "most of the preview should be painted";
  EXPECT_LT(diff / (3.0 * double(lit)), 25.0) << "the preview should look like the orthophoto";
}

TEST(RunEndToEnd, BresseSimplifiedIsWatertightAndWithinError) {
  LANDMESH_REQUIRE_SHARED(dsm, kBresseDsm);
  LANDMESH_REQUIRE_SHARED(ortho, kBresseOrtho);
  auto out = test::tempDir("bresse_simplified");
  auto r = test::runLandmesh("run --quiet --tile-size 64 --overlap 4 --dsm " + dsm + " --ortho " + ortho +
                             " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EvalReport e = evaluate(out, dsm, ortho);
  expectWatertightHeightField(e);
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  EXPECT_LT(report["triangles_out"].get<int64_t>(), report["triangles_in"].get<int64_t>() / 4);
  EXPECT_LT(e.textureMeanAbs, 8.0);
  expectPreviewShowsBresseOrtho(out, ortho);
}

// Tiny tiles on the synthetic town: at 32-pixel tiles the cut can meet
// seam points nanometres apart near a core corner (here the corner of tiles
// 32_11 .. 33_12), which must be one point, or the neighbour gets a
// zero-area triangle. The whole run stays a watertight height field.
TEST(RunEndToEnd, SyntheticTownAtTinyTilesIsWatertightWithoutSlivers) {
  auto scene = test::tempDir("town_tiny_tiles");
  TownOptions o;
  o.width = 448;
  o.height = 1120;
  ASSERT_TRUE(writeTownGeoTiffs(o, (scene / "dsm.tif").string(), (scene / "ortho.tif").string()).isOk());
  const std::string dsm = (scene / "dsm.tif").string();
  auto out = test::tempDir("town_tiny_tiles_out");
  auto r = test::runLandmesh("run --quiet --tile-size 32 --overlap 2 --dsm " + dsm + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EvalReport e = evaluate(out, dsm, "");
  expectWatertightHeightField(e);
  EXPECT_LE(e.maxError, 0.5);
}

// --ratio F keeps F of the grid's triangles, counted as the report counts
// them (the tiles' cores, after cut and stitching): at most F, and close to
// it where nothing (nodata outlines) holds the simplifier back: a budget of
// the whole window, overlap included, would end well over F.
TEST(RunEndToEnd, RatioKeepsThatShareOfTheGridsTriangles) {
  auto scene = test::tempDir("town_ratio");
  TownOptions o;
  o.width = o.height = 1024;
  ASSERT_TRUE(writeTownGeoTiffs(o, (scene / "dsm.tif").string(), (scene / "ortho.tif").string()).isOk());
  const std::string dsm = (scene / "dsm.tif").string();
  for (const double ratio : {0.01, 0.02}) {
    SCOPED_TRACE("ratio " + std::to_string(ratio));
    auto out = test::tempDir("town_ratio_out");
    auto r = test::runLandmesh("run --quiet --tile-size 256 --overlap 8 --ratio " + std::to_string(ratio) +
                               " --dsm " + dsm + " --out " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto report = nlohmann::json::parse(test::readText(out / "report.json"));
    const double kept = report["triangles_out"].get<double>() / report["triangles_in"].get<double>();
    EXPECT_LE(kept, ratio);
    EXPECT_GE(kept, 0.9 * ratio);
    expectWatertightHeightField(evaluate(out, dsm, ""));
    EXPECT_EQ((r.out + r.err).find("not reached"), std::string::npos);
  }
}

// --simplify-method greedy: greedy insertion alone in every tile, the
// seams cut and stitched as with qem: watertight, within --max-error, more
// triangles than qem, named in report.json; with --ratio it ends near F.
TEST(RunEndToEnd, GreedyMethodIsWatertightWithinErrorAndSaid) {
  auto scene = test::tempDir("town_greedy");
  TownOptions o;
  o.width = 900;
  o.height = 700;
  ASSERT_TRUE(writeTownGeoTiffs(o, (scene / "dsm.tif").string(), (scene / "ortho.tif").string()).isOk());
  const std::string dsm = (scene / "dsm.tif").string(), ortho = (scene / "ortho.tif").string();
  int64_t triangles[2] = {0, 0};
  for (const char* method : {"qem", "greedy"}) {
    SCOPED_TRACE(method);
    auto out = test::tempDir(std::string("town_greedy_out_") + method);
    auto r = test::runLandmesh("run --quiet --tile-size 256 --overlap 8 --simplify-method " + std::string(method) +
                               " --dsm " + dsm + " --ortho " + ortho + " --out " + out.string());
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EvalReport e = evaluate(out, dsm, ortho);
    expectWatertightHeightField(e);
    EXPECT_LE(e.maxError, 0.5 + 1e-4);  // OBJ heights have 4 decimals
    EXPECT_LT(e.textureMeanAbs, 8.0);
    auto report = nlohmann::json::parse(test::readText(out / "report.json"));
    EXPECT_EQ(report["options"]["simplify_method"], method);
    EXPECT_LE(report["max_error"].get<double>(), 0.5);
    triangles[std::string(method) == "greedy"] = report["triangles_out"].get<int64_t>();
    EXPECT_LT(report["triangles_out"].get<int64_t>(), report["triangles_in"].get<int64_t>() / 20);
  }
  EXPECT_GT(triangles[1], triangles[0]);
  auto out = test::tempDir("town_greedy_ratio");
  auto r = test::runLandmesh("run --quiet --tile-size 256 --overlap 8 --simplify-method greedy --ratio 0.01 --dsm " +
                             dsm + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  const double kept = report["triangles_out"].get<double>() / report["triangles_in"].get<double>();
  EXPECT_LE(kept, 0.01);
  EXPECT_GE(kept, 0.85 * 0.01);
  expectWatertightHeightField(evaluate(out, dsm, ""));
}

TEST(RunEndToEnd, GreedyMethodOnBresseKeepsItsHolesAndTheBound) {
  LANDMESH_REQUIRE_SHARED(dsm, kBresseDsm);
  auto out = test::tempDir("bresse_greedy");
  auto r = test::runLandmesh("run --quiet --tile-size 64 --overlap 4 --simplify-method greedy --dsm " + dsm +
                             " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EvalReport e = evaluate(out, dsm, "");
  expectWatertightHeightField(e);
  EXPECT_LE(e.maxError, 0.5 + 1e-4);
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  EXPECT_LT(report["triangles_out"].get<int64_t>(), report["triangles_in"].get<int64_t>() / 2);
}

// A budget below what the exact nodata outlines need is said on the
// summary line, with the share kept.
TEST(RunEndToEnd, UnreachableRatioIsSaid) {
  LANDMESH_REQUIRE_SHARED(dsm, kBresseDsm);
  auto out = test::tempDir("bresse_low_ratio");
  auto r = test::runLandmesh("run --quiet --tile-size 64 --overlap 4 --ratio 0.002 --dsm " + dsm + " --out " +
                             out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  const double kept = report["triangles_out"].get<double>() / report["triangles_in"].get<double>();
  ASSERT_GT(kept, 0.002 * 1.02) << "Bresse's holes should need more than 0.2 % of the triangles";
  EXPECT_NE((r.out + r.err).find("--ratio 0.002 not reached"), std::string::npos) << r.out << r.err;
}

TEST(RunEndToEnd, DsmWithoutATriangleIsSaid) {
  // All nodata, and a single row: both valid rasters, neither gives a
  // triangle; the run finishes (exit 0) and its summary says why it is empty.
  auto dir = test::tempDir("no_triangle");
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  for (const auto& [name, w, h] : {std::tuple{"nodata.tif", 40, 30}, std::tuple{"row.tif", 40, 1}}) {
    GDALDataset* ds = drv->Create((dir / name).c_str(), w, h, 1, GDT_Float32, nullptr);
    double gt[6] = {870000, 0.5, 0, 6617000, 0, -0.5};
    ds->SetGeoTransform(gt);
    ds->GetRasterBand(1)->SetNoDataValue(-9999);
    ds->GetRasterBand(1)->Fill(std::string(name) == "nodata.tif" ? -9999.0 : 12.0);
    GDALClose(ds);
    SCOPED_TRACE(name);
    auto r = test::runLandmesh("run --quiet --dsm " + (dir / name).string() + " --out " + (dir / ("out_" + std::string(name))).string());
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE((r.out + r.err).find("no triangle"), std::string::npos) << r.out << r.err;
  }
}

// A shared budget that small tiles over many nodata holes cannot meet
// within its bound: the tiles keep to the bound and keep more triangles,
// and the summary line says so (the run still exits 0).
TEST(RunEndToEnd, RatioOverBudgetKeepsTheBoundAndIsSaid) {
  const std::string dsm = (test::writeTownScene("ratio_holes", 320, 256, 1, 0.02) / "dsm.tif").string();
  auto out = test::tempDir("ratio_holes_out");
  auto r = test::runLandmesh("run --tile-size 64 --overlap 4 --ratio 0.01 --dsm " + dsm + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  const double bound = report["ratio_budget"]["bound_m"].get<double>();
  EXPECT_GT(report["triangles_out"].get<double>(), 1.02 * 0.01 * report["triangles_in"].get<double>());
  EXPECT_LE(report["max_error"].get<double>(), bound);
  EXPECT_NE((r.out + r.err).find("--ratio 0.01 not reached"), std::string::npos) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("tiles keep to the bound"), std::string::npos) << r.out << r.err;
  expectWatertightHeightField(evaluate(out, dsm, ""));
}

// Every key of report.json the README documents, with values that agree
// with each other, the plan and the inputs, on a generated textured scene
// with nodata holes and 3D Tiles (3 x 2 tiles, two parent levels above them).
TEST(RunEndToEnd, ReportHasEveryDocumentedKey) {
  auto scene = test::tempDir("report_scene");
  TownOptions o;
  o.width = 384;
  o.height = 256;
  o.holeFraction = 0.01;
  const std::string dsm = (scene / "dsm.tif").string(), ortho = (scene / "ortho.tif").string();
  ASSERT_TRUE(writeTownGeoTiffs(o, dsm, ortho).isOk());
  auto out = test::tempDir("report_out");
  auto r = test::runLandmesh("run --quiet --tile-size 128 --formats vrml,obj,3dtiles --dsm " + dsm + " --ortho " +
                             ortho + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  auto expectKeys = [](const nlohmann::json& j, std::initializer_list<const char*> keys, const std::string& where) {
    ASSERT_TRUE(j.is_object()) << where;
    for (const char* key : keys) EXPECT_TRUE(j.contains(key)) << where << "." << key;
  };
  expectKeys(report,
             {"version", "command", "inputs", "options", "plan", "origin", "crs", "tiles", "triangles_in",
              "triangles_out", "reduction", "max_error", "rmse", "holes", "seconds", "peak_rss_mb", "tile_list",
              "lod_levels", "georeference"},
             "report");
  EXPECT_EQ(report["version"], LANDMESH_VERSION);
  EXPECT_NE(report["command"].get<std::string>().find(" run "), std::string::npos) << report["command"];
  EXPECT_NE(report["command"].get<std::string>().find("--tile-size 128"), std::string::npos) << report["command"];

  // inputs: paths, sizes, CRS, pixel size, bounds, nodata; the DSM's scale and offset.
  for (const char* input : {"dsm", "ortho"})
    expectKeys(report["inputs"][input], {"path", "width", "height", "crs", "pixel_size", "bounds", "nodata"},
               std::string("inputs.") + input);
  const auto& in = report["inputs"]["dsm"];
  EXPECT_EQ(in["path"], dsm);
  EXPECT_EQ(in["width"], 384);
  EXPECT_EQ(in["height"], 256);
  EXPECT_EQ(in["crs"], report["crs"]);
  EXPECT_EQ(report["crs"], "EPSG:" + std::to_string(o.epsg));
  EXPECT_DOUBLE_EQ(in["pixel_size"][0].get<double>(), o.pixelSize);
  EXPECT_EQ(in["height_scale_offset"], nlohmann::json::array({1.0, 0.0}));
  EXPECT_EQ(report["inputs"]["ortho"]["path"], ortho);

  // options, as given and as defaulted.
  expectKeys(report["options"],
             {"tile_size", "overlap", "sampling", "max_error", "ratio", "simplify_method", "formats", "threads",
              "jpeg_quality", "crs", "vertical_crs"},
             "options");
  EXPECT_TRUE(report["options"]["crs"].is_null());
  EXPECT_TRUE(report["options"]["vertical_crs"].is_null());

  // georeference: the town's CRS names no vertical datum, so its heights are
  // taken as ellipsoidal, and it says so.
  expectKeys(report["georeference"],
             {"horizontal_crs", "vertical_crs", "vertical_crs_from", "to", "operation", "operation_accuracy_m", "grids"},
             "georeference");
  EXPECT_EQ(report["georeference"]["horizontal_crs"].get<std::string>().rfind("EPSG:" + std::to_string(o.epsg), 0), 0u);
  EXPECT_EQ(report["georeference"]["vertical_crs"], "ellipsoidal");
  EXPECT_EQ(report["georeference"]["vertical_crs_from"], "assumed");
  EXPECT_EQ(report["options"]["tile_size"], 128);
  EXPECT_EQ(report["options"]["simplify_method"], "qem");
  EXPECT_DOUBLE_EQ(report["options"]["max_error"].get<double>(), 0.5);
  EXPECT_TRUE(report["options"]["ratio"].is_null());

  // plan: equation (1) and the streaming order.
  expectKeys(report["plan"], {"Cs", "Ws", "Hs", "Nw", "Nh", "C0", "C1", "C2", "C3", "stream_order"}, "plan");
  EXPECT_EQ(report["plan"]["Cs"], 128);
  EXPECT_EQ(report["plan"]["Nw"], 3);
  EXPECT_EQ(report["plan"]["Nh"], 2);
  EXPECT_EQ(report["plan"]["stream_order"], "columns");  // fewer rows of tiles than columns, tiled GeoTIFFs

  // origin: the DSM's west and south edges, 0.
  ASSERT_EQ(report["origin"].size(), 3u);
  EXPECT_DOUBLE_EQ(report["origin"][0].get<double>(), o.west);
  EXPECT_DOUBLE_EQ(report["origin"][1].get<double>(), o.north - o.height * o.pixelSize);
  EXPECT_EQ(report["origin"][2].get<double>(), 0.0);

  // tiles
  expectKeys(report["tiles"], {"count", "done", "failed", "max_waiting_for_neighbours", "max_waiting_mb", "spilled"},
             "tiles");
  EXPECT_EQ(report["tiles"]["count"], 6);
  EXPECT_EQ(report["tiles"]["done"], 6);
  EXPECT_TRUE(report["tiles"]["failed"].is_array());
  EXPECT_TRUE(report["tiles"]["failed"].empty());
  EXPECT_GE(report["tiles"]["max_waiting_for_neighbours"].get<int>(), 1);
  EXPECT_LE(report["tiles"]["max_waiting_for_neighbours"].get<int>(), 6);
  EXPECT_EQ(report["tiles"]["spilled"], 0);

  // Triangles, reduction and error, and the per-tile list they sum up.
  const int64_t trianglesIn = report["triangles_in"], trianglesOut = report["triangles_out"];
  EXPECT_GT(trianglesIn, 180000);  // 2 per grid cell, less the holes
  EXPECT_LE(trianglesIn, 2 * 383 * 255);
  EXPECT_GT(trianglesOut, 0);
  EXPECT_LT(trianglesOut, trianglesIn / 10);
  EXPECT_NEAR(report["reduction"].get<double>(), 1.0 - double(trianglesOut) / double(trianglesIn), 1e-12);
  EXPECT_GT(report["max_error"].get<double>(), 0.2);
  EXPECT_LE(report["max_error"].get<double>(), 0.5);
  EXPECT_GT(report["rmse"].get<double>(), 0.0);
  EXPECT_LT(report["rmse"].get<double>(), report["max_error"].get<double>());
  ASSERT_EQ(report["tile_list"].size(), 6u);
  int64_t sumIn = 0, sumOut = 0;
  double maxError = 0;
  for (const auto& t : report["tile_list"]) {
    expectKeys(t,
               {"name", "row", "col", "core", "triangles_in", "triangles_out", "rmse", "max_error", "filled_pixels",
                "open_pixels"},
               "tile_list[]");
    EXPECT_EQ(t["name"], std::to_string(t["row"].get<int>()) + "_" + std::to_string(t["col"].get<int>()));
    EXPECT_EQ(t["core"].size(), 4u);
    sumIn += t["triangles_in"].get<int64_t>();
    sumOut += t["triangles_out"].get<int64_t>();
    maxError = std::max(maxError, t["max_error"].get<double>());
  }
  EXPECT_EQ(sumIn, trianglesIn);
  EXPECT_EQ(sumOut, trianglesOut);
  EXPECT_DOUBLE_EQ(maxError, report["max_error"].get<double>());

  // holes: none filled (no --fill-holes), the town's nodata pixels open.
  expectKeys(report["holes"], {"filled_pixels", "open_pixels"}, "holes");
  EXPECT_EQ(report["holes"]["filled_pixels"], 0);
  EXPECT_GT(report["holes"]["open_pixels"].get<int64_t>(), 0);

  // seconds: the total and thread-seconds per stage; peak memory.
  expectKeys(report["seconds"], {"total", "per_stage_thread_seconds"}, "seconds");
  EXPECT_GT(report["seconds"]["total"].get<double>(), 0.0);
  expectKeys(report["seconds"]["per_stage_thread_seconds"],
             {"read", "mesh", "simplify", "cut", "stitch", "texture", "write", "globe"},
             "seconds.per_stage_thread_seconds");
  EXPECT_GT(report["seconds"]["per_stage_thread_seconds"]["simplify"].get<double>(), 0.0);
  EXPECT_GT(report["seconds"]["per_stage_thread_seconds"]["globe"].get<double>(), 0.0);
  EXPECT_GT(report["peak_rss_mb"].get<double>(), 1.0);

  // lod_levels: level 1 has 2 x 1 tiles over the 3 x 2 leaves, level 2 is the root.
  ASSERT_EQ(report["lod_levels"].size(), 2u);
  int64_t children = trianglesOut;
  for (std::size_t L = 0; L < report["lod_levels"].size(); ++L) {
    const auto& level = report["lod_levels"][L];
    expectKeys(level, {"level", "tiles", "triangles", "children_triangles", "max_error", "sampling", "thread_seconds"},
               "lod_levels[]");
    EXPECT_EQ(level["level"], L + 1);
    EXPECT_EQ(level["sampling"], 1 << (L + 1));
    EXPECT_EQ(level["children_triangles"], children);
    EXPECT_LE(level["triangles"].get<int64_t>(), children);
    EXPECT_LE(level["max_error"].get<double>(), 0.5 * (1 << (L + 1)));
    expectKeys(level["thread_seconds"], {"build", "all"}, "lod_levels[].thread_seconds");
    children = level["triangles"].get<int64_t>();
  }
  EXPECT_EQ(report["lod_levels"][0]["tiles"], 2);
  EXPECT_EQ(report["lod_levels"][1]["tiles"], 1);

  // --update (nothing changed here: tests/cli/update_test.cpp changes
  // inputs) adds `update`; the other keys stay.
  auto update = test::runLandmesh("run --quiet --tile-size 128 --formats vrml,obj,3dtiles --dsm " + dsm + " --ortho " +
                                  ortho + " --out " + out.string() + " --update");
  ASSERT_EQ(update.exitCode, 0) << update.err;
  const auto updated = nlohmann::json::parse(test::readText(out / "report.json"));
  for (const auto& [key, value] : report.items()) EXPECT_TRUE(updated.contains(key)) << "after --update: " << key;
  expectKeys(updated["update"],
             {"rounds", "tiles_hashed", "hash_seconds", "recomputed", "files_rewritten", "files_unchanged", "tiles"},
             "update");
  expectKeys(updated["update"]["recomputed"], {"inputs", "seam", "missing", "parent"}, "update.recomputed");
  EXPECT_EQ(updated["update"]["tiles_hashed"], 0);  // nothing changed: the stored blocks spare every tile
  EXPECT_TRUE(updated["update"]["tiles"].is_array());
  EXPECT_EQ(updated["tile_list"], report["tile_list"]);
  EXPECT_FALSE(report.contains("update"));

  // Without --ortho: no JPEG, no texture coordinates in the OBJ; the
  // report's inputs have no ortho; no lod_levels without 3dtiles.
  auto untextured = test::tempDir("report_untextured");
  ASSERT_EQ(test::runLandmesh("run --quiet --tile-size 128 --dsm " + dsm + " --out " + untextured.string()).exitCode, 0);
  const auto plain = nlohmann::json::parse(test::readText(untextured / "report.json"));
  EXPECT_FALSE(plain["inputs"].contains("ortho") && !plain["inputs"]["ortho"].is_null());
  EXPECT_FALSE(plain.contains("lod_levels"));
  EXPECT_FALSE(std::filesystem::exists(untextured / "tiles" / "0_0.jpg"));
  EXPECT_EQ(test::readText(untextured / "tiles" / "0_0.obj").find("\nvt "), std::string::npos);
}

// The real Bresse sample: the report's origin is its GeoTIFF's west and
// south edges as GDAL reads them.
TEST(RunEndToEnd, ReportOriginOfARealDsm) {
  LANDMESH_REQUIRE_SHARED(dsm, kBresseDsm);
  auto out = test::tempDir("bresse_report");
  auto r = test::runLandmesh("run --quiet --tile-size 64 --overlap 4 --dsm " + dsm + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  GDALAllRegister();
  GDALDataset* ds = GDALDataset::Open(dsm.c_str(), GDAL_OF_RASTER);
  ASSERT_NE(ds, nullptr);
  double gt[6];
  ds->GetGeoTransform(gt);
  EXPECT_DOUBLE_EQ(report["origin"][0].get<double>(), gt[0]);
  EXPECT_DOUBLE_EQ(report["origin"][1].get<double>(), gt[3] + gt[5] * ds->GetRasterYSize());
  EXPECT_EQ(report["origin"][2].get<double>(), 0.0);
  GDALClose(ds);
  EXPECT_EQ(report["plan"]["Nw"], 4);
  EXPECT_EQ(report["plan"]["Nh"], 2);
  EXPECT_EQ(report["tiles"]["count"], 8);
  EXPECT_TRUE(report["tiles"]["failed"].empty());
}

// The same bytes for 1 thread, 2 threads with one dense tile at a time, and
// 2 threads with every waiting tile spilled to disk, on `dsm` + `ortho` run
// with `options`; `minFiles` guards against comparing empty folders.
void expectByteIdenticalForAnyThreadCount(const std::string& name, const std::string& options, std::size_t minFiles) {
  auto one = test::tempDir(name + "_threads1"), two = test::tempDir(name + "_threads2");
  const std::string common = "run --quiet " + options;
  auto r1 = test::runLandmesh(common + " --threads 1 --out " + one.string());
  ASSERT_EQ(r1.exitCode, 0) << r1.err;
  auto r2 = test::runLandmesh(common + " --threads 2 --dense-tiles 1 --out " + two.string());
  ASSERT_EQ(r2.exitCode, 0) << r2.err;
  auto spill = test::tempDir(name + "_threads_spill");
  auto r3 = test::runLandmesh(common + " --threads 2 --park-mb 0 --out " + spill.string());
  ASSERT_EQ(r3.exitCode, 0) << r3.err;
  auto report = nlohmann::json::parse(test::readText(spill / "report.json"));
  EXPECT_GT(report["tiles"]["spilled"].get<int64_t>(), 0);
  EXPECT_TRUE(std::filesystem::is_empty(spill / ".landmesh" / "tmp"));
  // (index.html names the output folder.)
  auto a = test::folderFiles(one, {"report.json", ".landmesh", "index.html"});
  for (const auto& other : {two, spill}) {
    auto b = test::folderFiles(other, {"report.json", ".landmesh", "index.html"});
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), minFiles);
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].first, b[i].first);
      EXPECT_TRUE(a[i].second == b[i].second) << a[i].first << " differs in " << other;
    }
  }
}

// A generated town with nodata holes, textured, every format (3D Tiles
// parents included): 5 x 4 tiles of 64 pixels.
TEST(RunEndToEnd, OutputIsByteIdenticalForAnyThreadCountOnAGeneratedScene) {
  auto scene = test::tempDir("threads_scene");
  TownOptions o;
  o.width = 300;
  o.height = 250;
  o.holeFraction = 0.02;
  o.seed = 7;
  const std::string dsm = (scene / "dsm.tif").string(), ortho = (scene / "ortho.tif").string();
  ASSERT_TRUE(writeTownGeoTiffs(o, dsm, ortho).isOk());
  expectByteIdenticalForAnyThreadCount(
      "town", "--tile-size 64 --overlap 4 --formats vrml,obj,glb,3dtiles --dsm " + dsm + " --ortho " + ortho,
      20u * 6u);
}

// --simplify-method paper: the paper's own simplifier (segmentation, the
// bucket queue, the heap) in every tile: watertight, within --max-error,
// textured, named in report.json, and the same bytes for any thread count.
TEST(RunEndToEnd, PaperMethodIsWatertightWithinErrorAndTheSameForAnyThreadCount) {
  auto scene = test::tempDir("town_paper");
  TownOptions o;
  o.width = 400;
  o.height = 300;
  o.holeFraction = 0.01;
  o.seed = 5;
  const std::string dsm = (scene / "dsm.tif").string(), ortho = (scene / "ortho.tif").string();
  ASSERT_TRUE(writeTownGeoTiffs(o, dsm, ortho).isOk());
  const std::string options = "--tile-size 128 --overlap 4 --simplify-method paper --dsm " + dsm + " --ortho " + ortho;
  auto out = test::tempDir("town_paper_out");
  auto r = test::runLandmesh("run --quiet " + options + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EvalReport e = evaluate(out, dsm, ortho);
  expectWatertightHeightField(e);
  EXPECT_LE(e.maxError, 0.5 + 1e-4);  // OBJ heights have 4 decimals
  EXPECT_LT(e.textureMeanAbs, 8.0);
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  EXPECT_EQ(report["options"]["simplify_method"], "paper");
  EXPECT_LE(report["max_error"].get<double>(), 0.5);
  EXPECT_LT(report["triangles_out"].get<int64_t>(), report["triangles_in"].get<int64_t>() / 20);
  expectByteIdenticalForAnyThreadCount("town_paper", options, 12u * 2u);
}

// The generated town of w x h pixels in tempDir(name), its DSM a smooth
// slope east of its western third: the towers and trees in one part,
// nothing in the rest. Returns the DSM's path.
std::string writeHalfTownDsm(const std::string& name, int w, int h) {
  const std::string path = (test::writeTownScene(name, w, h, 1) / "dsm.tif").string();
  GDALAllRegister();
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE);
  EXPECT_NE(ds, nullptr);
  if (!ds) return path;
  std::vector<float> z(std::size_t(w) * h);
  GDALRasterBand* band = ds->GetRasterBand(1);
  EXPECT_EQ(band->RasterIO(GF_Read, 0, 0, w, h, z.data(), w, h, GDT_Float32, 0, 0), CE_None);
  for (int j = 0; j < h; ++j)
    for (int i = w / 3; i < w; ++i) z[std::size_t(j) * w + i] = 100.0f + 0.02f * float(i) + 0.01f * float(j);
  EXPECT_EQ(band->RasterIO(GF_Write, 0, 0, w, h, z.data(), w, h, GDT_Float32, 0, 0), CE_None);
  GDALClose(ds);
  return path;
}

// --ratio shares one budget over the raster: the smooth tiles give their
// triangles to the rough ones, every tile ends within one bound (said in
// report.json as ratio_budget.bound_m), seams included, and the bytes are
// the same for any thread count.
TEST(RunEndToEnd, RatioSharesOneBoundOverTheRasterSeamsIncluded) {
  const std::string dsm = writeHalfTownDsm("ratio_half_rough", 768, 512);
  const double ratio = 0.01;
  const std::string options = "--tile-size 128 --overlap 4 --ratio 0.01 --dsm " + dsm;
  auto out = test::tempDir("ratio_half_rough_out");
  auto r = test::runLandmesh("run --quiet " + options + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  ASSERT_TRUE(report.contains("ratio_budget")) << report.dump(2);
  const double bound = report["ratio_budget"]["bound_m"].get<double>();
  const double in = report["triangles_in"].get<double>(), kept = report["triangles_out"].get<double>();
  EXPECT_GT(bound, 0.0);
  EXPECT_LE(report["ratio_budget"]["triangles"].get<double>(), ratio * in);
  EXPECT_LE(kept, ratio * in);
  EXPECT_GE(kept, 0.8 * ratio * in);
  EXPECT_LE(report["max_error"].get<double>(), bound);
  EXPECT_GT(report["seconds"]["per_stage_thread_seconds"]["ratio_budget"].get<double>(), 0.0);
  EvalReport e = evaluate(out, dsm, "");
  expectWatertightHeightField(e);
  EXPECT_LE(e.maxError, bound + 1e-4);  // OBJ heights have 4 decimals
  // The rough third holds most of the triangles.
  int64_t rough = 0, all = 0;
  for (const auto& t : report["tile_list"]) {
    all += t["triangles_out"].get<int64_t>();
    if (t["col"].get<int>() < 2) rough += t["triangles_out"].get<int64_t>();
  }
  EXPECT_GT(rough, all * 3 / 4) << rough << " of " << all;
  expectByteIdenticalForAnyThreadCount("ratio_half_rough", options, 6u * 4u);
}

TEST(RunEndToEnd, OutputIsByteIdenticalForAnyThreadCountOnBresse) {
  LANDMESH_REQUIRE_SHARED(dsm, kBresseDsm);
  LANDMESH_REQUIRE_SHARED(ortho, kBresseOrtho);
  expectByteIdenticalForAnyThreadCount("bresse", "--tile-size 64 --overlap 4 --dsm " + dsm + " --ortho " + ortho,
                                       8u * 4u);
}

// A raster wider than tall, stored in tiles, streams column by column: the
// tiles waiting for a neighbour are about one column of them, not one row.
// Striped, it streams row by row (column order would decode each strip
// once per column). The tiles are the same bytes either way.
TEST(RunEndToEnd, WideTiledRasterStreamsByColumnsWithTheSameTiles) {
  auto scene = test::tempDir("town_wide");
  TownOptions o;
  o.width = 1280;
  o.height = 192;
  const std::string dsm = (scene / "dsm.tif").string(), ortho = (scene / "ortho.tif").string();
  ASSERT_TRUE(writeTownGeoTiffs(o, dsm, ortho).isOk());
  // The same rasters in strips (one block per row).
  const std::string dsmStriped = (scene / "dsm_striped.tif").string();
  const std::string orthoStriped = (scene / "ortho_striped.tif").string();
  ASSERT_TRUE(test::translateRaster(dsm, dsmStriped, {"-of", "GTiff", "-co", "TILED=NO"}));
  ASSERT_TRUE(test::translateRaster(ortho, orthoStriped, {"-of", "GTiff", "-co", "TILED=NO"}));
  auto tiled = test::tempDir("town_wide_tiled"), striped = test::tempDir("town_wide_striped");
  const std::string common = "run --quiet --threads 1 --tile-size 64 --overlap 4 --formats obj,glb,3dtiles";
  auto a = test::runLandmesh(common + " --dsm " + dsm + " --ortho " + ortho + " --out " + tiled.string());
  ASSERT_EQ(a.exitCode, 0) << a.err;
  auto b = test::runLandmesh(common + " --dsm " + dsmStriped + " --ortho " + orthoStriped + " --out " + striped.string());
  ASSERT_EQ(b.exitCode, 0) << b.err;
  auto ra = nlohmann::json::parse(test::readText(tiled / "report.json"));
  auto rb = nlohmann::json::parse(test::readText(striped / "report.json"));
  ASSERT_EQ(ra["plan"]["Nw"], 20);
  ASSERT_EQ(ra["plan"]["Nh"], 3);
  EXPECT_EQ(ra["plan"]["stream_order"], "columns");
  EXPECT_EQ(rb["plan"]["stream_order"], "rows");
  EXPECT_LE(ra["tiles"]["max_waiting_for_neighbours"].get<int>(), 3 + 2);
  EXPECT_GE(rb["tiles"]["max_waiting_for_neighbours"].get<int>(), 20);
  // (index.html names the output folder and the inputs.)
  auto fa = test::folderFiles(tiled, {"report.json", ".landmesh", "index.html"});
  auto fb = test::folderFiles(striped, {"report.json", ".landmesh", "index.html"});
  ASSERT_EQ(fa.size(), fb.size());
  ASSERT_GT(fa.size(), 60u * 3u);  // obj (+ jpg), glb and the 3D Tiles levels
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].first, fb[i].first);
    EXPECT_TRUE(fa[i].second == fb[i].second) << fa[i].first << " differs";
  }
  expectWatertightHeightField(evaluate(tiled, dsm, ortho));
}

// The orthophoto warped to another grid of the same CRS: finer pixels and an
// extent that is larger on two sides and smaller on the others.
std::string warpOrtho(const std::string& src, const std::filesystem::path& dst, double pixel) {
  GDALAllRegister();
  GDALDatasetH in = GDALOpen(src.c_str(), GA_ReadOnly);
  double gt[6];
  GDALGetGeoTransform(in, gt);
  const double w = GDALGetRasterXSize(in) * gt[1], h = GDALGetRasterYSize(in) * -gt[5];
  const double xmin = gt[0] - 7.3, xmax = gt[0] + w - 5.1, ymax = gt[3] + 4.2, ymin = gt[3] - h + 3.3;
  std::vector<std::string> args = {"-te", std::to_string(xmin), std::to_string(ymin), std::to_string(xmax),
                                   std::to_string(ymax), "-tr", std::to_string(pixel), std::to_string(pixel),
                                   "-r", "bilinear", "-of", "GTiff"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  GDALWarpAppOptions* opts = GDALWarpAppOptionsNew(argv.data(), nullptr);
  int bad = 0;
  GDALDatasetH out = GDALWarp(dst.c_str(), nullptr, 1, &in, opts, &bad);
  GDALWarpAppOptionsFree(opts);
  EXPECT_NE(out, nullptr);
  GDALClose(out);
  GDALClose(in);
  return dst.string();
}

TEST(RunEndToEnd, OrthoOnAnotherGridIsResampledToEachTile) {
  LANDMESH_REQUIRE_SHARED(dsm, kBresseDsm);
  LANDMESH_REQUIRE_SHARED(ortho, kBresseOrtho);
  auto dir = test::tempDir("ortho_grid");
  const std::string fine = warpOrtho(ortho, dir / "fine.tif", 0.25);
  auto r = test::runLandmesh("run --quiet --tile-size 64 --overlap 4 --dsm " + dsm + " --ortho " + fine + " --out " +
                             (dir / "out").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // The texture has the orthophoto's resolution: 64 px of 0.5 m at 0.25 m.
  const std::string jpeg = test::readText(dir / "out" / "tiles" / "0_1.jpg");
  std::vector<uint8_t> rgb;
  int jw = 0, jh = 0;
  ASSERT_TRUE(decodeJpeg(std::vector<uint8_t>(jpeg.begin(), jpeg.end()), &rgb, &jw, &jh).isOk());
  EXPECT_EQ(jw, 128);
  EXPECT_EQ(jh, 128);
  EvalReport e = evaluate(dir / "out", dsm, fine);
  expectWatertightHeightField(e);
  EXPECT_GT(e.textureSamples, 20000);
  EXPECT_LT(e.textureMeanAbs, 8.0);
}

// Writes a small GeoTIFF with `bands` bands in EPSG `epsg` at (x0, y0).
std::string writeRaster(const std::filesystem::path& path, int bands, int epsg, double x0, double y0) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), 32, 32, bands, bands == 1 ? GDT_Float32 : GDT_Byte, nullptr);
  double gt[6] = {x0, 0.5, 0, y0, 0, -0.5};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  srs.importFromEPSG(epsg);
  ds->SetSpatialRef(&srs);
  for (int b = 1; b <= bands; ++b) ds->GetRasterBand(b)->Fill(10.0 * b);
  GDALClose(ds);
  return path.string();
}

int lineCount(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(RunEndToEnd, BadUsageAndBadInputExitTwoWithOneLineNamingIt) {
  auto dir = test::tempDir("bad_inputs");
  const std::string dsm = writeRaster(dir / "dsm.tif", 1, 2154, 870000, 6617000);
  const std::string ortho = writeRaster(dir / "ortho.tif", 3, 2154, 870000, 6617000);
  const std::string otherCrs = writeRaster(dir / "utm.tif", 3, 32631, 870000, 6617000);
  const std::string far = writeRaster(dir / "far.tif", 3, 2154, 100000, 6000000);
  const std::string gray = writeRaster(dir / "gray.tif", 1, 2154, 870000, 6617000);
  const std::string twoBands = writeRaster(dir / "two.tif", 2, 2154, 870000, 6617000);
  const std::string lonLat = writeRaster(dir / "lonlat.tif", 1, 4326, 2.0, 48.0);  // degrees east and north
  std::string ortho16;
  {  // a 16-bit orthophoto
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    ortho16 = (dir / "ortho16.tif").string();
    GDALDataset* o = drv->Create(ortho16.c_str(), 32, 32, 3, GDT_UInt16, nullptr);
    double gt[6] = {870000, 0.5, 0, 6617000, 0, -0.5};
    o->SetGeoTransform(gt);
    OGRSpatialReference srs;
    srs.importFromEPSG(2154);
    o->SetSpatialRef(&srs);
    GDALClose(o);
  }
  { std::ofstream(dir / "text.tif") << "this is not a raster\n"; }
  {  // a complex-typed DSM and a rotated one
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    GDALDataset* c = drv->Create((dir / "complex.tif").c_str(), 8, 8, 1, GDT_CInt16, nullptr);
    GDALClose(c);
    GDALDataset* r = drv->Create((dir / "rotated.tif").c_str(), 8, 8, 1, GDT_Float32, nullptr);
    double gt[6] = {870000, 0.5, 0.1, 6617000, 0.1, -0.5};
    r->SetGeoTransform(gt);
    GDALClose(r);
  }
  const std::string out = " --out " + (dir / "out").string();
  struct Case {
    std::string args, mustName;
  } cases[] = {
      {"run --dsm " + (dir / "missing.tif").string() + out, "missing.tif"},
      {"run --dsm " + (dir / "text.tif").string() + out, "text.tif"},
      {"run --dsm " + dsm + " --tile-size 0" + out, "--tile-size"},
      {"run --dsm " + dsm + " --tile-size 16 --overlap 9" + out, "--overlap"},
      {"run --dsm " + dsm + " --ortho " + otherCrs + out, "CRS"},
      {"run --dsm " + dsm + " --ortho " + far + out, "does not overlap"},
      {"run --dsm " + dsm + " --ortho " + gray + out, "gray.tif"},
      {"run --dsm " + twoBands + out, "two.tif"},
      {"run --dsm " + lonLat + out, "geographic"},
      {"run --dsm " + dsm + " --ortho " + ortho16 + out, "UInt16"},
      {"plan --dsm " + lonLat, "lonlat.tif"},
      {"run --dsm " + dsm + " --sampling 0" + out, "--sampling"},
      {"run --dsm " + (dir / "complex.tif").string() + out, "not a real number type"},
      {"run --dsm " + (dir / "rotated.tif").string() + out, "rotated"},
      {"run --dsm " + dsm + " --overlap -1" + out, "--overlap"},
      {"run --dsm " + dsm + " --threads -2" + out, "--threads"},
      {"run --dsm " + dsm + " --formats vrml,png" + out, "--formats"},
      {"run --dsm " + dsm + " --formats glb --glb-compression zip" + out, "--glb-compression"},
      {"run --dsm " + dsm + " --max-error -1" + out, "--max-error"},
      {"run --dsm " + dsm + " --ratio 2" + out, "--ratio"},
      {"run --dsm " + dsm + " --simplify-method fast" + out, "--simplify-method"},
      {"run --dsm " + dsm + " --jpeg-quality 0" + out, "--jpeg-quality"},
      {"run --dsm " + dsm + " --max-error 1 --ratio 0.1" + out, "--ratio"},
      {"run --dsm " + dsm, "--out"},
      {"run --dsm " + dsm + " --bogus 3" + out, "--bogus"},
      {"plan --dsm " + (dir / "missing.tif").string(), "missing.tif"},
      {"frobnicate", "frobnicate"},
  };
  for (const Case& c : cases) {
    auto r = test::runLandmesh(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.mustName), std::string::npos) << c.args << "\n" << r.err;
  }
  // Nothing was written for any of them.
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "report.json"));
}

TEST(RunEndToEnd, RefusesAFolderWithSomeoneElsesFiles) {
  auto dir = test::tempDir("foreign_out");
  const std::string dsm = writeRaster(dir / "dsm.tif", 1, 2154, 870000, 6617000);
  std::filesystem::create_directories(dir / "out");
  { std::ofstream(dir / "out" / "thesis.txt") << "precious\n"; }
  auto r = test::runLandmesh("run --quiet --dsm " + dsm + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--force"), std::string::npos);
  EXPECT_EQ(test::readText(dir / "out" / "thesis.txt"), "precious\n");
  // A previous landmesh run is fine to write over.
  auto first = test::runLandmesh("run --quiet --dsm " + dsm + " --out " + (dir / "run").string());
  ASSERT_EQ(first.exitCode, 0) << first.err;
  EXPECT_EQ(test::runLandmesh("run --quiet --dsm " + dsm + " --out " + (dir / "run").string()).exitCode, 0);
}

TEST(RunEndToEnd, PlanPrintsEquationOne) {
  auto dir = test::tempDir("plan");
  const std::string dsm = writeRaster(dir / "dsm.tif", 1, 2154, 870000, 6617000);
  auto r = test::runLandmesh("plan --dsm " + dsm + " --tile-size 10 --overlap 2 --sampling 3");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto plan = nlohmann::json::parse(r.out);
  EXPECT_EQ(plan["Cs"], 4);
  EXPECT_EQ(plan["Ws"], 11);
  EXPECT_EQ(plan["Nw"], 3);
  EXPECT_EQ(plan["C0"], 8);
  EXPECT_EQ(plan["C2"], 11 - 8 + 2);
}

TEST(RunEndToEnd, VersionAndHelp) {
  auto v = test::runLandmesh("--version");
  EXPECT_EQ(v.exitCode, 0);
  EXPECT_NE((v.out + v.err).find("landmesh " LANDMESH_VERSION), std::string::npos);
  auto h = test::runLandmesh("run --help");
  EXPECT_EQ(h.exitCode, 0);
  for (const char* opt : {"--dsm", "--ortho", "--out", "--tile-size", "--overlap", "--sampling", "--max-error", "--ratio",
                          "--simplify-method", "--formats", "--threads", "--jpeg-quality", "--quiet"}) {
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
  }
}

}  // namespace
}  // namespace landmesh
