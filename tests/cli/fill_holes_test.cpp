// `landmesh run --fill-holes PX` end to end: the filled heights do not depend
// on the tile size, the overlap or the thread count (the same heights at
// every pixel centre as one tile over the whole raster, and as the checker's
// fill of the whole DSM at once); larger holes stay open; report.json counts
// the filled pixels; the checker measures the error on the DSM's own pixels;
// bad values exit 2.
#include <gdal.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "landmesh/eval/run_evaluator.hpp"
#include "landmesh/synth/town_generator.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

// A synthetic town with nodata discs of 1-6 pixels radius (bounding boxes
// 3 to 13 pixels across): at --fill-holes 7 about half of them are filled.
const fs::path& holedTown() {
  static const fs::path dir = [] {
    fs::path d = test::tempDir("fill_scene");
    TownOptions o;
    o.width = 300;
    o.height = 240;
    o.seed = 11;
    o.holeFraction = 0.04;
    EXPECT_TRUE(writeTownGeoTiffs(o, (d / "dsm.tif").string(), (d / "ortho.tif").string()).isOk());
    return d;
  }();
  return dir;
}

std::string runArgs(const fs::path& out, const std::string& options) {
  const fs::path& s = holedTown();
  return "run --quiet --dsm " + (s / "dsm.tif").string() + " --ortho " + (s / "ortho.tif").string() + " --out " +
         out.string() + " " + options;
}

EvalReport check(const fs::path& out) {
  EvalOptions o;
  o.outDir = out.string();
  o.dsmPath = (holedTown() / "dsm.tif").string();
  EvalReport r;
  Status s = evaluateRun(o, &r);
  EXPECT_TRUE(s.isOk()) << s.message();
  return r;
}

void expectWatertightOverTheFilledGrid(const EvalReport& r, const std::string& what) {
  EXPECT_EQ(r.cracks, 0) << what;
  EXPECT_EQ(r.tJunctions, 0) << what;
  EXPECT_EQ(r.nonManifoldEdges, 0) << what;
  EXPECT_EQ(r.flipped, 0) << what;
  EXPECT_EQ(r.degenerate, 0) << what;
  EXPECT_EQ(r.nodataTouching, 0) << what;  // no triangle over a hole left open
  EXPECT_EQ(r.uncovered, 0) << what;       // every filled pixel is meshed
  EXPECT_EQ(r.coveredTwice, 0) << what;
  EXPECT_EQ(r.overlapOther, 0) << what;
}

// Heights of the OBJ vertices of a run, by their "x y" text.
std::map<std::string, std::string> vertexHeights(const fs::path& out) {
  std::map<std::string, std::string> heights;
  for (auto& e : fs::directory_iterator(out / "tiles")) {
    if (e.path().extension() != ".obj") continue;
    std::ifstream in(e.path());
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("v ", 0) != 0) continue;
      std::istringstream f(line.substr(2));
      std::string x, y, z;
      f >> x >> y >> z;
      heights[x + " " + y] = z;
    }
  }
  return heights;
}

nlohmann::json report(const fs::path& out) { return nlohmann::json::parse(test::readText(out / "report.json")); }

TEST(FillHoles, FilledHeightsDoNotDependOnTileSizeOverlapOrThreads) {
  // One tile over the whole raster: no window, no cut; its vertices are the
  // pixel centres with their (filled) heights.
  const fs::path one = test::tempDir("fill_one_tile");
  auto r = test::runLandmesh(runArgs(one, "--no-simplify --formats obj --fill-holes 7 --tile-size 300"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto reference = vertexHeights(one);
  const int64_t filled = report(one)["holes"]["filled_pixels"].get<int64_t>();
  ASSERT_GT(filled, 500);
  EvalReport e = check(one);
  EXPECT_EQ(e.filledPixels, filled);
  EXPECT_LT(e.maxErrorFilled, 1e-4);  // the checker's fill of the whole DSM, to the writer's 0.1 mm
  for (const char* options : {"--tile-size 32 --overlap 0 --threads 2", "--tile-size 64 --overlap 3 --threads 1",
                              "--tile-size 100 --overlap 8 --threads 2", "--tile-size 47 --overlap 7 --threads 2"}) {
    const fs::path out = test::tempDir("fill_tiled");
    r = test::runLandmesh(runArgs(out, std::string("--no-simplify --formats obj --fill-holes 7 ") + options));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto got = vertexHeights(out);
    // Every pixel centre of the single tile, at the same height (the tiled
    // runs also have the points where their cores cut the grid's cells).
    int64_t differ = 0, missing = 0;
    for (const auto& [xy, z] : reference) {
      auto it = got.find(xy);
      if (it == got.end()) ++missing;
      else differ += it->second != z;
    }
    EXPECT_EQ(missing, 0) << options;
    EXPECT_EQ(differ, 0) << options;
    EXPECT_EQ(report(out)["holes"]["filled_pixels"].get<int64_t>(), filled) << options;
    e = check(out);
    expectWatertightOverTheFilledGrid(e, options);
    EXPECT_LT(e.maxErrorFilled, 1e-4) << options;
    EXPECT_LT(e.maxError, 1e-4) << options;
  }
}

TEST(FillHoles, SimplifiedRunKeepsTheBoundOnTheDsmAndIsIdenticalForAnyThreadCount) {
  const fs::path a = test::tempDir("fill_threads_1"), b = test::tempDir("fill_threads_2");
  const std::string options = "--tile-size 64 --overlap 4 --fill-holes 7 --formats obj,vrml";
  auto r = test::runLandmesh(runArgs(a, options + " --threads 1"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = test::runLandmesh(runArgs(b, options + " --threads 2 --park-mb 0 --dense-tiles 1"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto fa = test::folderFiles(a, {"report.json", ".landmesh"}), fb = test::folderFiles(b, {"report.json", ".landmesh"});
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t k = 0; k < fa.size(); ++k) {
    EXPECT_EQ(fa[k].first, fb[k].first);
    EXPECT_TRUE(fa[k].second == fb[k].second) << fa[k].first << " differs between 1 and 2 threads";
  }
  const EvalReport e = check(a);
  expectWatertightOverTheFilledGrid(e, "simplified");
  EXPECT_GT(e.filledPixels, 500);
  EXPECT_LE(e.maxError, 0.5 + 1e-6);        // the DSM's own pixels
  EXPECT_LE(e.maxErrorFilled, 0.5 + 1e-6);  // the filled ones, against their filled heights
}

TEST(FillHoles, ReportCountsFilledAndOpenPixelsAndLargerHolesStayOpen) {
  const fs::path off = test::tempDir("fill_off"), on = test::tempDir("fill_on");
  ASSERT_EQ(test::runLandmesh(runArgs(off, "--tile-size 64")).exitCode, 0);
  ASSERT_EQ(test::runLandmesh(runArgs(on, "--tile-size 64 --fill-holes 7")).exitCode, 0);
  const auto before = report(off), after = report(on);
  const int64_t holes = before["holes"]["open_pixels"].get<int64_t>();
  const int64_t filled = after["holes"]["filled_pixels"].get<int64_t>();
  EXPECT_EQ(before["holes"]["filled_pixels"].get<int64_t>(), 0);
  EXPECT_EQ(before["options"]["fill_holes"].get<int>(), 0);
  EXPECT_EQ(after["options"]["fill_holes"].get<int>(), 7);
  EXPECT_GT(filled, holes / 10);
  EXPECT_LT(filled, holes);  // discs wider than 7 pixels stay open
  EXPECT_EQ(after["holes"]["open_pixels"].get<int64_t>(), holes - filled);
  int64_t perTile = 0;
  for (const auto& t : after["tile_list"]) perTile += t["filled_pixels"].get<int64_t>();
  EXPECT_EQ(perTile, filled);
  EXPECT_EQ(check(on).filledPixels, filled);
  // The filled run keeps more of the grid: the holes' cells are meshed.
  EXPECT_GT(after["triangles_in"].get<int64_t>(), before["triangles_in"].get<int64_t>());
  // --fill-holes is part of what --resume checks.
  auto other = test::runLandmesh(runArgs(on, "--tile-size 64 --resume"));
  EXPECT_EQ(other.exitCode, 2) << other.err;
  EXPECT_NE(other.err.find("--resume"), std::string::npos) << other.err;
  EXPECT_EQ(test::runLandmesh(runArgs(on, "--tile-size 64 --fill-holes 7 --resume")).exitCode, 0);
}

// Black pixels of a run's preview.png (where no triangle is seen from above).
int64_t blackPreviewPixels(const fs::path& out) {
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen((out / "preview.png").string().c_str(), GA_ReadOnly);
  if (!ds) return -1;
  const int w = GDALGetRasterXSize(ds), h = GDALGetRasterYSize(ds);
  std::vector<uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  int bands[3] = {1, 2, 3};
  const bool ok = GDALDatasetRasterIO(ds, GF_Read, 0, 0, w, h, rgb.data(), w, h, GDT_Byte, 3, bands, 3, 3 * w, 1) == CE_None;
  GDALClose(ds);
  if (!ok) return -1;
  int64_t black = 0;
  for (std::size_t k = 0; k < rgb.size(); k += 3) black += rgb[k] + rgb[k + 1] + rgb[k + 2] == 0;
  return black;
}

// The real Bresse sample's one-pixel lidar voids (dark diamonds in a
// viewer, black dots in preview.png) are gone at --fill-holes 3; its larger
// voids stay open; the bound holds on the DSM's own pixels.
TEST(FillHoles, BresseOnePixelVoidsAreFilled) {
  LANDMESH_REQUIRE_SHARED(dsm, "ign-bresse-village/dsm_050cm_holes.tif");
  LANDMESH_REQUIRE_SHARED(ortho, "ign-bresse-village/ortho_rgb_050cm_filled.tif");
  const fs::path off = test::tempDir("fill_bresse_off"), on = test::tempDir("fill_bresse_on");
  const std::string args = "run --quiet --tile-size 64 --overlap 4 --dsm " + dsm + " --ortho " + ortho + " --out ";
  ASSERT_EQ(test::runLandmesh(args + off.string()).exitCode, 0);
  auto r = test::runLandmesh(args + on.string() + " --fill-holes 3");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto before = report(off), after = report(on);
  const int64_t holes = before["holes"]["open_pixels"].get<int64_t>();
  const int64_t filled = after["holes"]["filled_pixels"].get<int64_t>();
  EXPECT_EQ(holes, 887);  // 3.5 % of 200 x 126
  EXPECT_GT(filled, 100);  // 105 holes of one pixel, and small ones
  EXPECT_LT(filled, holes / 4);
  EXPECT_EQ(after["holes"]["open_pixels"].get<int64_t>(), holes - filled);
  const int64_t blackBefore = blackPreviewPixels(off), blackAfter = blackPreviewPixels(on);
  EXPECT_NEAR(double(blackBefore - blackAfter), double(filled), 0.05 * double(filled));
  EvalOptions o;
  o.outDir = on.string();
  o.dsmPath = dsm;
  EvalReport e;
  ASSERT_TRUE(evaluateRun(o, &e).isOk());
  EXPECT_EQ(e.filledPixels, filled);
  expectWatertightOverTheFilledGrid(e, "Bresse");
  EXPECT_LE(e.maxError, 0.5 + 1e-6);
  EXPECT_LE(e.maxErrorFilled, 0.5 + 1e-6);
}

TEST(FillHoles, BadValuesExitTwoWithOneLineBeforeAnyWork) {
  struct Case {
    const char* options;
    const char* says;
  };
  for (const Case& c : {Case{"--fill-holes -1", "--fill-holes: must be >= 0 sampled pixels"},
                        Case{"--fill-holes 65 --tile-size 64", "--fill-holes 65 is larger than a tile (Cs = 64"},
                        Case{"--fill-holes 17 --tile-size 32 --sampling 2", "--fill-holes 17 is larger than a tile (Cs = 16"},
                        Case{"--fill-holes x", "--fill-holes"}}) {
    const fs::path out = test::tempDir("fill_bad");
    fs::remove_all(out);
    auto r = test::runLandmesh(runArgs(out, c.options));
    EXPECT_EQ(r.exitCode, 2) << c.options;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.options << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.options << ": nothing may be written";
  }
}

}  // namespace
}  // namespace landmesh
