// `landmesh run --update` end to end on a generated town: after a change to
// a block of the DSM (or of the orthophoto), the updated folder holds the
// bytes of a fresh run on the new inputs, every file whose bytes did not
// change keeps its modification time, report.json says what was recomputed
// and why; what needs a full run (another size, CRS, option or version, no
// run at all) exits 2 with one line and leaves the folder as it was.
#include <gdal.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "landmesh/synth/town_generator.hpp"
#include "landmesh/tiling/tile_plan.hpp"
#include "test_support.hpp"
#include "town_scene.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

// 640 x 512 pixels: 5 x 4 tiles of 128.
const fs::path& townScene() {
  static const fs::path dir = test::writeTownScene("update_scene", 640, 512, 7);
  return dir;
}

std::string runArgs(const fs::path& dsm, const fs::path& ortho, const fs::path& out, const std::string& options = "") {
  return "run --quiet --tile-size 128 --overlap 4 --dsm " + dsm.string() + " --ortho " + ortho.string() + " --out " +
         out.string() + options;
}

// Adds `delta` to every band of the size x size pixels at (x0, y0) of
// `path` (in place); a negative delta on 8-bit colour inverts it instead
// (255 - v: never clamped into no change).
void changeBlock(const fs::path& path, int x0, int y0, int size, double delta) {
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen(path.string().c_str(), GA_Update);
  ASSERT_NE(ds, nullptr) << path;
  for (int b = 1; b <= GDALGetRasterCount(ds); ++b) {
    GDALRasterBandH band = GDALGetRasterBand(ds, b);
    std::vector<double> v(static_cast<std::size_t>(size) * size);
    ASSERT_EQ(GDALRasterIO(band, GF_Read, x0, y0, size, size, v.data(), size, size, GDT_Float64, 0, 0), CE_None);
    for (double& x : v) x = delta < 0 ? 255.0 - x : x + delta;
    ASSERT_EQ(GDALRasterIO(band, GF_Write, x0, y0, size, size, v.data(), size, size, GDT_Float64, 0, 0), CE_None);
  }
  GDALClose(ds);
}

using Files = std::map<std::string, std::string>;
using Times = std::map<std::string, fs::file_time_type>;

// The run's outputs (bytes), report.json and the bookkeeping aside.
Files outputs(const fs::path& out) {
  Files m;
  for (auto& [name, bytes] : test::folderFiles(out, {"report.json", ".landmesh"})) m[name] = bytes;
  return m;
}

Times mtimes(const fs::path& out) {
  Times t;
  for (const auto& [name, bytes] : outputs(out)) t[name] = fs::last_write_time(out / name);
  return t;
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(test::readText(p)); }

// The number of lines of a message (its trailing newline ends the last).
int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A full run of the scene into DIR/name, then the DSM (or the orthophoto)
// changed at (x0, y0), then --update of that folder and a fresh run on the
// changed inputs into FRESH/name (the same folder name: index.html holds
// it). Checks bytes, modification times and report.json; returns the
// report's "update" object.
// `size` x `size` pixels are changed (the orthophoto's pixels with
// `changeOrtho`); `orthoSource` is the orthophoto to start from.
nlohmann::json updateMatchesAFreshRun(const std::string& tag, const std::string& options, bool changeOrtho, int x0,
                                      int y0, std::set<std::string>* rewrittenLeaves, int size = 20,
                                      const fs::path& orthoSource = townScene() / "ortho.tif") {
  const fs::path work = test::tempDir("update_" + tag);
  const fs::path dsm = work / "dsm.tif", ortho = work / "ortho.tif";
  fs::copy_file(townScene() / "dsm.tif", dsm);
  fs::copy_file(orthoSource, ortho);
  fs::create_directories(work / "updated");
  fs::create_directories(work / "fresh");
  const fs::path out = work / "updated" / "town", fresh = work / "fresh" / "town";
  auto full = test::runLandmesh(runArgs(dsm, ortho, out, options));
  EXPECT_EQ(full.exitCode, 0) << full.err;
  const Files before = outputs(out);
  const Times timesBefore = mtimes(out);
  if (changeOrtho) changeBlock(ortho, x0, y0, size, -1.0);
  else changeBlock(dsm, x0, y0, size, 4.0);
  auto update = test::runLandmesh(runArgs(dsm, ortho, out, options + " --update"));
  EXPECT_EQ(update.exitCode, 0) << update.err;
  auto ref = test::runLandmesh(runArgs(dsm, ortho, fresh, options));
  EXPECT_EQ(ref.exitCode, 0) << ref.err;

  const Files after = outputs(out), expected = outputs(fresh);
  EXPECT_EQ(after.size(), expected.size()) << tag;
  for (const auto& [name, bytes] : expected) {
    auto it = after.find(name);
    EXPECT_TRUE(it != after.end() && it->second == bytes) << tag << ": " << name << " differs from a fresh run";
  }
  // Files whose bytes did not change were not written again.
  const Times timesAfter = mtimes(out);
  int changedFiles = 0;
  for (const auto& [name, bytes] : before) {
    if (!after.count(name)) continue;
    if (after.at(name) == bytes) {
      EXPECT_EQ(timesAfter.at(name), timesBefore.at(name)) << tag << ": " << name << " was rewritten unchanged";
    } else {
      ++changedFiles;
      const fs::path p(name);
      if (p.parent_path() == "tiles") rewrittenLeaves->insert(p.stem().string());
    }
  }
  EXPECT_GT(changedFiles, 0) << tag << ": the change should show";
  const nlohmann::json report = readJson(out / "report.json");
  EXPECT_TRUE(report.contains("update")) << tag;
  return report.value("update", nlohmann::json::object());
}

// The tiles the report lists for `reason`.
std::set<std::string> listed(const nlohmann::json& u, const std::string& reason) {
  std::set<std::string> names;
  for (const auto& t : u.at("tiles"))
    if (t.at("reason") == reason) names.insert(t.at("tile").get<std::string>());
  return names;
}

TEST(Update, AChangeInsideATileRecomputesItAndItsSeamNeighboursOnly) {
  std::set<std::string> leaves;
  // Inside the core of tile 1_2 (rows 128..255, columns 256..383).
  const nlohmann::json u = updateMatchesAFreshRun("inside", "", false, 310, 180, &leaves);
  EXPECT_EQ(listed(u, "inputs"), (std::set<std::string>{"1_2"}));
  for (const std::string& t : listed(u, "seam"))
    EXPECT_TRUE(t == "0_2" || t == "2_2" || t == "1_1" || t == "1_3") << t;
  for (const std::string& t : leaves) {
    EXPECT_TRUE(t == "1_2" || listed(u, "seam").count(t)) << t << " was rewritten but not listed";
  }
  EXPECT_LE(leaves.size(), 5u);
  EXPECT_EQ(u.at("recomputed").at("inputs"), 1);
  EXPECT_EQ(u.at("recomputed").at("parent"), 0);
  for (const auto& t : u.at("tiles"))
    if (t.at("reason") == "seam") EXPECT_EQ(t.at("of"), "1_2");
}

// --ratio: the budget is shared over the raster, so the update measures
// every tile again; the tiles whose share moved are computed again with the
// changed one, and the result is still a fresh run's bytes.
TEST(Update, WithARatioTheSharedBudgetIsMeasuredAgainAndMatchesAFreshRun) {
  std::set<std::string> leaves;
  const nlohmann::json u = updateMatchesAFreshRun("ratio", " --ratio 0.02", false, 310, 180, &leaves, 40);
  EXPECT_TRUE(listed(u, "inputs").count("1_2")) << u.dump();
  for (const std::string& t : leaves)
    EXPECT_TRUE(listed(u, "inputs").count(t) || listed(u, "seam").count(t)) << t << " was rewritten but not listed";
}

TEST(Update, AChangeAcrossACornerOfFourTilesAndTheTilesetParents) {
  std::set<std::string> leaves;
  // Across the corner of tiles 1_1, 1_2, 2_1 and 2_2 (column 256, row 256).
  const nlohmann::json u = updateMatchesAFreshRun("corner", " --formats obj,3dtiles", false, 246, 246, &leaves);
  EXPECT_EQ(listed(u, "inputs"), (std::set<std::string>{"1_1", "1_2", "2_1", "2_2"}));
  EXPECT_GT(u.at("recomputed").at("parent"), 0);
  // Every parent above a changed leaf is listed, up to the root.
  const std::set<std::string> parents = listed(u, "parent");
  EXPECT_TRUE(parents.count("lod1/0_0") && parents.count("lod1/1_1")) << u.dump();
  EXPECT_FALSE(parents.count("lod1/0_2")) << "no leaf below it changed";
  EXPECT_LE(leaves.size(), 9u) << "the target: at most 9 leaf tiles";
}

TEST(Update, AnOrthophotoChangeRewritesTheTexture) {
  std::set<std::string> leaves;
  const nlohmann::json u = updateMatchesAFreshRun("ortho", "", true, 40, 40, &leaves);
  EXPECT_TRUE(listed(u, "inputs").count("0_0")) << u.dump();
  EXPECT_TRUE(leaves.count("0_0"));
}

// The pixels at the very edge of a tile's window (read by it, outside its
// core) and, on an orthophoto of another grid (resampled when read), the
// orthophoto pixels there: the tile is found changed, whatever the stored
// blocks it is found through.
TEST(Update, ChangesAtTheEdgeOfATilesReadsAreFound) {
  TilePlan plan;
  ASSERT_TRUE(makeTilePlan(640, 512, {128, 4, 1}, &plan).isOk());
  const PixelRect window = plan.meshWindow({1, 1});
  std::set<std::string> leaves;
  // The last column the window reads, in tile 1_2's core.
  nlohmann::json u = updateMatchesAFreshRun("edge_dsm", "", false, static_cast<int>(window.x1 - 1), 190, &leaves, 1);
  EXPECT_TRUE(listed(u, "inputs").count("1_1")) << u.dump();
  EXPECT_TRUE(listed(u, "inputs").count("1_2")) << u.dump();
  EXPECT_LT(u.at("tiles_hashed").get<int>(), 20) << "the stored blocks should spare most tiles";
  // An orthophoto of 0.3 m pixels (the DSM's are 0.2 m), shifted by 0.1 m:
  // the first row of the window's ground, read through GDAL's resampling.
  const fs::path shifted = test::tempDir("update_ortho_grid") / "ortho.tif";
  const double west = 700000.0 - 0.1, north = 5420000.0 + 0.1;
  ASSERT_TRUE(test::translateRaster((townScene() / "ortho.tif").string(), shifted.string(),
                                    {"-tr", "0.3", "0.3", "-projwin", std::to_string(west), std::to_string(north),
                                     std::to_string(west + 640 * 0.2 + 0.3), std::to_string(north - 512 * 0.2 - 0.3),
                                     "-co", "TILED=YES", "-co", "BLOCKXSIZE=64", "-co", "BLOCKYSIZE=64"}));
  const int orthoRow = static_cast<int>(std::floor((window.y0 * 0.2 + 0.1) / 0.3));
  leaves.clear();
  u = updateMatchesAFreshRun("edge_ortho", "", true, 130, orthoRow, &leaves, 3, shifted);
  EXPECT_FALSE(listed(u, "inputs").empty()) << u.dump();
  EXPECT_LT(u.at("tiles_hashed").get<int>(), 20) << u.dump();
}

// An update killed (SIGKILL) or stopped (SIGTERM) at any moment leaves a
// folder that does not look finished, and the next --update completes it
// to the bytes of a fresh run on the new inputs.
TEST(Update, AnInterruptedUpdateIsCompletedByTheNext) {
  const fs::path work = test::tempDir("update_interrupted");
  const fs::path dsm = work / "dsm.tif", ortho = townScene() / "ortho.tif";
  fs::copy_file(townScene() / "dsm.tif", dsm);
  fs::create_directories(work / "base");
  const fs::path base = work / "base" / "town";
  ASSERT_EQ(test::runLandmesh(runArgs(dsm, ortho, base)).exitCode, 0);
  changeBlock(dsm, 100, 90, 400, 4.0);  // most of the tiles
  fs::create_directories(work / "fresh");
  ASSERT_EQ(test::runLandmesh(runArgs(dsm, ortho, work / "fresh" / "town")).exitCode, 0);
  const Files expected = outputs(work / "fresh" / "town"), before = outputs(base);
  std::mt19937 rng(28);
  for (int trial = 0; trial < 4; ++trial) {
    const std::string what = "trial " + std::to_string(trial);
    const fs::path dir = work / ("t" + std::to_string(trial));
    fs::create_directories(dir);
    const fs::path out = dir / "town";
    fs::copy(base, out, fs::copy_options::recursive);
    const int signal = trial == 3 ? SIGTERM : SIGKILL;
    const fs::path err = dir / "stderr.txt";
    pid_t pid = test::spawnLandmesh(runArgs(dsm, ortho, out, " --update"), err.string());
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(20, 400)(rng)));
    kill(pid, signal);
    int status = 0;
    waitpid(pid, &status, 0);
    const bool stopped = WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0);
    // Stopped before it changed anything (or after its last file), the
    // folder is a finished run, of the old inputs (or the new); else it
    // has no report.json.
    if (stopped && fs::exists(out / "report.json")) {
      const Files now = outputs(out);
      EXPECT_TRUE(now == before || now == expected) << what << ": an interrupted update looks finished";
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGTERM)
      EXPECT_NE(test::readText(err).find("--update completes it"), std::string::npos) << test::readText(err);
    auto again = test::runLandmesh(runArgs(dsm, ortho, out, " --update"));
    ASSERT_EQ(again.exitCode, 0) << what << ": " << again.err;
    const Files got = outputs(out);
    EXPECT_EQ(got.size(), expected.size()) << what;
    for (const auto& [name, bytes] : expected)
      EXPECT_TRUE(got.count(name) && got.at(name) == bytes) << what << ": " << name << " differs from a fresh run";
  }
}

TEST(Update, NothingChangedWritesNothing) {
  const fs::path work = test::tempDir("update_same");
  const fs::path out = work / "town";
  const fs::path dsm = townScene() / "dsm.tif", ortho = townScene() / "ortho.tif";
  ASSERT_EQ(test::runLandmesh(runArgs(dsm, ortho, out)).exitCode, 0);
  const Files before = outputs(out);
  const Times times = mtimes(out);
  auto again = test::runLandmesh(runArgs(dsm, ortho, out, " --update --threads 1"));
  ASSERT_EQ(again.exitCode, 0) << again.err;
  EXPECT_EQ(outputs(out), before);
  EXPECT_EQ(mtimes(out), times);
  const nlohmann::json u = readJson(out / "report.json").at("update");
  EXPECT_EQ(u.at("tiles").size(), 0u);
  EXPECT_EQ(u.at("files_rewritten"), 0);
}

TEST(Update, WhatNeedsAFullRunExitsTwoWithOneLine) {
  const fs::path work = test::tempDir("update_refused");
  const fs::path dsm = townScene() / "dsm.tif", ortho = townScene() / "ortho.tif";
  const fs::path out = work / "town";
  ASSERT_EQ(test::runLandmesh(runArgs(dsm, ortho, out)).exitCode, 0);
  const Files before = outputs(out);
  const Times times = mtimes(out);
  auto refused = [&](const fs::path& d, const fs::path& o, const fs::path& folder, const std::string& options,
                     const std::string& says) {
    auto r = test::runLandmesh(runArgs(d, o, folder, options + " --update"));
    EXPECT_EQ(r.exitCode, 2) << options << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << options << ": " << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << options << ": " << r.err;
  };
  // An empty folder, a missing one, a folder that is no run.
  fs::create_directories(work / "empty");
  refused(dsm, ortho, work / "empty", "", "no landmesh run");
  refused(dsm, ortho, work / "absent", "", "no landmesh run");
  // Other options.
  refused(dsm, ortho, out, " --max-error 0.3", "full run");
  refused(dsm, ortho, out, " --sampling 2", "--tile-size, --overlap or --sampling");
  // Another raster size; another CRS.
  const fs::path cropped = work / "cropped.tif", moved = work / "utm33.tif", movedOrtho = work / "utm33_ortho.tif";
  ASSERT_TRUE(test::translateRaster(dsm.string(), cropped.string(), {"-srcwin", "0", "0", "600", "512"}));
  refused(cropped, ortho, out, "", "size changed");
  ASSERT_TRUE(test::translateRaster(dsm.string(), moved.string(), {"-a_srs", "EPSG:25833"}));
  ASSERT_TRUE(test::translateRaster(ortho.string(), movedOrtho.string(), {"-a_srs", "EPSG:25833"}));
  refused(moved, movedOrtho, out, "", "CRS changed");
  // Not with --resume, --force or --shard.
  auto both = test::runLandmesh(runArgs(dsm, ortho, out, " --update --resume"));
  EXPECT_EQ(both.exitCode, 2) << both.err;
  // Untouched by all of that.
  EXPECT_EQ(outputs(out), before);
  EXPECT_EQ(mtimes(out), times);
  // Another version's folder.
  nlohmann::json run = readJson(out / ".landmesh" / "run.json");
  run["version"] = "0.0.1";
  std::ofstream(out / ".landmesh" / "run.json") << run.dump(2) << "\n";
  refused(dsm, ortho, out, "", "landmesh 0.0.1");
}

}  // namespace
}  // namespace landmesh
