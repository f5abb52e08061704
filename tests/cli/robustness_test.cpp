// Nightly-run robustness: SIGKILL, SIGTERM and SIGINT at random points
// then --resume give the bytes of an uninterrupted run and nothing
// incomplete ever has a final name (SIGTERM and SIGINT stop the run with
// one line and 143 / 130); a write failure is named, exits 1, and resumes; a corrupt input block
// fails exactly the tiles that read it.
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "landmesh/io/atomic_file.hpp"
#include "landmesh/synth/town_generator.hpp"
#include "landmesh/tiling/tile_plan.hpp"
#include "test_support.hpp"
#include "town_scene.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

// A small synthetic town (DSM + ortho) shared by the tests of this file.
const fs::path& townScene() {
  static const fs::path dir = test::writeTownScene("robust_scene", 900, 700, 5, 0.01);
  return dir;
}

std::string runArgs(const fs::path& out) {
  const fs::path& s = townScene();
  return "run --quiet --tile-size 128 --overlap 4 --dsm " + (s / "dsm.tif").string() + " --ortho " +
         (s / "ortho.tif").string() + " --out " + out.string();
}

std::map<std::string, std::string> outputs(const fs::path& out) {
  std::map<std::string, std::string> m;
  for (auto& [name, bytes] : test::folderFiles(out, {"report.json", ".landmesh"})) m[name] = bytes;
  return m;
}

const std::map<std::string, std::string>& reference() {
  static const std::map<std::string, std::string> ref = [] {
    fs::path out = test::tempDir("robust_reference");
    auto r = test::runLandmesh(runArgs(out));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return outputs(out);
  }();
  return ref;
}

// The tiles of the reference run (its plan: 900 x 700 at tile size 128).
constexpr int kReferenceTiles = 8 * 6;

// Waits until `out`'s manifest lists at least `tiles` tiles or the process
// `pid` has ended, so that a signal lands at a moment chosen by the run's
// progress, not by the machine's speed. Returns false when it ended first.
bool waitForFinishedTiles(const fs::path& out, int tiles, pid_t pid) {
  const fs::path manifest = out / ".landmesh" / "manifest.jsonl";
  for (;;) {
    const std::string text = fs::exists(manifest) ? test::readText(manifest) : std::string();
    if (std::count(text.begin(), text.end(), '\n') >= tiles && fs::exists(out / ".landmesh")) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

TEST(Robustness, KilledRunsResumeToTheSameBytesAndNeverLookFinished) {
  const auto& ref = reference();
  ASSERT_GT(ref.size(), 40u);
  std::mt19937 rng(2026);
  int interrupted = 0, whileTilesLeft = 0;
  for (int trial = 0; trial < 8; ++trial) {
    fs::path out = test::tempDir("robust_kill_" + std::to_string(trial));
    fs::remove_all(out);
    // After 0 .. all tiles are finished (with all, while the scene files and
    // the report are written, or after the run ended).
    const int after = std::uniform_int_distribution<int>(0, kReferenceTiles)(rng);
    whileTilesLeft += after < kReferenceTiles;
    pid_t pid = test::spawnLandmesh(runArgs(out));
    const bool running = waitForFinishedTiles(out, after, pid);
    int status = 0;
    if (running) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
    }
    const bool killed = running && WIFSIGNALED(status);
    interrupted += killed;
    // report.json is written last: a run killed before it has none, and one
    // killed after it (while tearing down) must already be complete.
    if (killed && fs::exists(out / "report.json")) {
      EXPECT_EQ(outputs(out).size(), ref.size()) << "a killed run left a report while outputs were missing (trial "
                                                  << trial << ")";
    }
    // Every file that has its final name is complete.
    if (fs::exists(out / "tiles")) {
      for (auto& [name, bytes] : outputs(out)) {
        auto it = ref.find(name);
        ASSERT_NE(it, ref.end()) << name << " is not an output name";
        EXPECT_TRUE(it->second == bytes) << name << " has its final name but is incomplete (trial " << trial << ")";
      }
    }
    auto resumed = test::runLandmesh(runArgs(out) + " --resume");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    auto got = outputs(out);
    ASSERT_EQ(got.size(), ref.size()) << "trial " << trial;
    for (auto& [name, bytes] : ref) EXPECT_TRUE(got[name] == bytes) << name << " differs after resume, trial " << trial;
  }
  EXPECT_GE(interrupted, whileTilesLeft) << "a run cannot end before its last tile is finished";
}

// SIGTERM and SIGINT at random moments: the run stops taking tiles, ends
// within seconds with one line and 143 / 130 (or 0 when it had finished),
// leaves no report.json and nothing incomplete under a final name, and
// --resume completes it to the uninterrupted run's bytes.
TEST(Robustness, SignalledRunsStopCleanlyAndResumeToTheSameBytes) {
  const auto& ref = reference();
  std::mt19937 rng(143);
  int interrupted = 0;
  const int trials = 4;
  for (int trial = 0; trial < trials; ++trial) {
    const int signal = trial % 2 ? SIGINT : SIGTERM;
    const std::string what = std::string(signal == SIGINT ? "SIGINT" : "SIGTERM") + ", trial " + std::to_string(trial);
    fs::path out = test::tempDir("robust_signal_" + std::to_string(trial));
    fs::remove_all(out);
    // In a folder of this process's own: another test binary running the
    // same test at once must not write into it.
    const fs::path err = test::tempDir("robust_signal_err_" + std::to_string(trial)) / "stderr.txt";
    // After 0 .. a third of the tiles are finished: a row of tiles waiting
    // for their neighbours and the dense ones in flight are fewer than the
    // rest, so the run always has tiles it must not take any more. (From
    // the moment the run has its folder: a signal before the process has
    // set up its handlers ends it like any program.)
    const int after = std::uniform_int_distribution<int>(0, kReferenceTiles / 3)(rng);
    pid_t pid = test::spawnLandmesh(runArgs(out), err.string());
    ASSERT_TRUE(waitForFinishedTiles(out, after, pid)) << what << ": the run ended before it was signalled";
    kill(pid, signal);
    const auto signalled = std::chrono::steady_clock::now();
    int status = 0;
    waitpid(pid, &status, 0);
    const double toExit = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
    ASSERT_TRUE(WIFEXITED(status)) << "ended by the signal instead of stopping: " << what;
    const int code = WEXITSTATUS(status);
    const std::string line = test::readText(err);
    if (code == 0) {  // it had finished all its tiles
      EXPECT_TRUE(fs::exists(out / "report.json")) << what;
      EXPECT_EQ(outputs(out), ref) << what;
      continue;
    }
    ++interrupted;
    EXPECT_EQ(code, 128 + signal) << what << ": " << line;
    EXPECT_LT(toExit, 10.0) << what;
    EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << what << ": " << line;
    EXPECT_NE(line.find(signal == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"), std::string::npos)
        << line;
    EXPECT_NE(line.find("--resume"), std::string::npos) << line;
    EXPECT_FALSE(fs::exists(out / "report.json")) << "an interrupted run looks finished: " << what;
    if (fs::exists(out / "tiles")) {
      for (auto& [name, bytes] : outputs(out)) {
        auto it = ref.find(name);
        ASSERT_NE(it, ref.end()) << name << " is not an output name";
        EXPECT_TRUE(it->second == bytes) << name << " has its final name but is incomplete: " << what;
      }
    }
    auto resumed = test::runLandmesh(runArgs(out) + " --resume");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    auto got = outputs(out);
    ASSERT_EQ(got.size(), ref.size()) << what;
    for (auto& [name, bytes] : ref) EXPECT_TRUE(got[name] == bytes) << name << " differs after resume: " << what;
  }
  EXPECT_EQ(interrupted, trials) << "every signal lands while tiles are left";
}

TEST(Robustness, ResumeOfAFinishedRunRedoesNothingAndRefusesOtherOptions) {
  const auto& ref = reference();
  fs::path out = test::tempDir("robust_resume_done");
  ASSERT_EQ(test::runLandmesh(runArgs(out)).exitCode, 0);
  const auto before = fs::last_write_time(out / "tiles" / "0_0.obj");
  auto again = test::runLandmesh(runArgs(out) + " --resume");
  ASSERT_EQ(again.exitCode, 0) << again.err;
  EXPECT_EQ(fs::last_write_time(out / "tiles" / "0_0.obj"), before);
  EXPECT_EQ(outputs(out), ref);
  // A damaged tile is detected by its checksum and redone.
  { std::ofstream(out / "tiles" / "2_3.obj", std::ios::app) << "# damaged\n"; }
  ASSERT_EQ(test::runLandmesh(runArgs(out) + " --resume").exitCode, 0);
  EXPECT_EQ(outputs(out), ref);
  // Other options: refused, naming --resume.
  for (const char* options : {" --max-error 0.3", " --simplify-method greedy"}) {
    auto other = test::runLandmesh(runArgs(out) + " --resume" + options);
    EXPECT_EQ(other.exitCode, 2) << options;
    EXPECT_NE(other.err.find("--resume"), std::string::npos) << options << other.err;
  }
  // The default method named: the same run.
  EXPECT_EQ(test::runLandmesh(runArgs(out) + " --resume --simplify-method qem").exitCode, 0);
  EXPECT_EQ(outputs(out), ref);
  // A folder another landmesh version made: refused, naming both versions
  // (its finished tiles' seams would not match this version's new tiles).
  {
    std::ifstream in(out / ".landmesh" / "run.json");
    nlohmann::json run = nlohmann::json::parse(in);
    run["version"] = "0.0.1";
    std::ofstream(out / ".landmesh" / "run.json") << run.dump(2) << "\n";
  }
  auto older = test::runLandmesh(runArgs(out) + " --resume");
  EXPECT_EQ(older.exitCode, 2) << older.err;
  EXPECT_NE(older.err.find("landmesh 0.0.1"), std::string::npos) << older.err;
  EXPECT_NE(older.err.find(LANDMESH_VERSION), std::string::npos) << older.err;
}

// --resume trusts a folder made by the same landmesh version, so the tiles
// may change only together with the version (CMakeLists.txt): the bytes of
// this file's reference run are pinned to it. When this fails after a
// change to the output, raise the version and put the new pair here. (GCC
// builds only: another compiler may round differently.) preview.png is not
// pinned: every run and every resume composes it again from the tiles'
// patches, so its encoding can change without a version (CHANGELOG.md
// says which versions changed which tiles).
TEST(Robustness, TilesChangeOnlyWithTheVersion) {
#if defined(__clang__) || !defined(__GNUC__)
  GTEST_SKIP() << "the pinned bytes are those of a GCC build";
#else
  static constexpr const char* kVersion = "0.7.0";
  static constexpr uint64_t kTilesChecksum = 0xd004f6f7f3f9f419ULL;
  std::string all;
  for (const auto& [name, bytes] : reference())
    if (name != "preview.png") all += name + '\n' + std::to_string(checksum64(bytes)) + '\n';
  const uint64_t sum = checksum64(all);
  char hex[32];
  std::snprintf(hex, sizeof hex, "0x%016llxULL", static_cast<unsigned long long>(sum));
  EXPECT_STREQ(LANDMESH_VERSION, kVersion) << "the version changed: pin its tiles here (kVersion, kTilesChecksum = "
                                           << hex << ")";
  EXPECT_EQ(sum, kTilesChecksum) << "the tiles changed without a new version: raise VERSION in CMakeLists.txt "
                                 << "and set kVersion to it and kTilesChecksum = " << hex;
#endif
}

TEST(Robustness, WriteFailureIsNamedExitsOneAndResumes) {
  const auto& ref = reference();
  fs::path out = test::tempDir("robust_ulimit");
  // (stderr in a folder of this run's own: not shared through /tmp with a
  // concurrent copy of the test, and removed with the others.)
  const fs::path errFile = test::tempDir("robust_ulimit_err") / "err.txt";
  // 48 KB file size limit: the larger tiles cannot be written.
  const std::string cmd = "bash -c 'ulimit -f 48; " + std::string(LANDMESH_BINARY) + " " + runArgs(out) + "' 2>" +
                          errFile.string();
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 1);
  const std::string err = test::readText(errFile);
  EXPECT_NE(err.find("tile "), std::string::npos) << err;
  EXPECT_NE(err.find("cannot write"), std::string::npos) << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  auto resumed = test::runLandmesh(runArgs(out) + " --resume");
  ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
  EXPECT_EQ(outputs(out), ref);
}

TEST(Robustness, TruncatedInputBlockFailsExactlyTheTilesThatReadIt) {
  GDALAllRegister();
  fs::path dir = test::tempDir("robust_corrupt");
  const std::string src = (townScene() / "dsm.tif").string();
  const std::string dsm = (dir / "dsm_deflate.tif").string();
  ASSERT_TRUE(test::translateRaster(src, dsm, {"-co", "TILED=YES", "-co", "BLOCKXSIZE=128", "-co", "BLOCKYSIZE=128",
                                              "-co", "COMPRESS=DEFLATE"}));
  // Truncate the file in the middle of block (column 3, last row): that block
  // and every block stored after it can no longer be read.
  GDALDataset* ds = GDALDataset::Open(dsm.c_str(), GDAL_OF_RASTER);
  GDALRasterBand* band = ds->GetRasterBand(1);
  int nbx = 0, nby = 0, bw = 0, bh = 0;
  band->GetBlockSize(&bw, &bh);
  nbx = (ds->GetRasterXSize() + bw - 1) / bw;
  nby = (ds->GetRasterYSize() + bh - 1) / bh;
  auto blockItem = [&](const char* what, int x, int y) {
    const char* v = band->GetMetadataItem((std::string(what) + std::to_string(x) + "_" + std::to_string(y)).c_str(), "TIFF");
    return v ? std::stol(v) : -1L;
  };
  const long cut = blockItem("BLOCK_OFFSET_", 3, nby - 1) + blockItem("BLOCK_SIZE_", 3, nby - 1) / 2;
  ASSERT_GT(cut, 0);
  std::vector<std::pair<int, int>> damaged;
  for (int y = 0; y < nby; ++y)
    for (int x = 0; x < nbx; ++x)
      if (blockItem("BLOCK_OFFSET_", x, y) + blockItem("BLOCK_SIZE_", x, y) > cut) damaged.emplace_back(x, y);
  GDALClose(ds);
  ASSERT_FALSE(damaged.empty());
  fs::resize_file(dsm, static_cast<std::uintmax_t>(cut));
  fs::path out = dir / "out";
  auto r = test::runLandmesh("run --quiet --tile-size 128 --overlap 4 --dsm " + dsm + " --out " + out.string());
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("dsm_deflate.tif"), std::string::npos) << r.err;
  // The tiles whose meshed window overlaps that block, and only them, failed.
  TilePlan plan;
  ASSERT_TRUE(makeTilePlan(900, 700, {128, 4, 1}, &plan).isOk());
  std::set<std::string> expected;
  for (int64_t i = 0; i < plan.tileCount(); ++i) {
    const PixelRect w = plan.toOriginal(plan.meshWindow(plan.keyOf(i)));
    for (auto [x, y] : damaged)
      if (w.x0 < (x + 1) * bw && w.x1 > x * bw && w.y0 < (y + 1) * bh && w.y1 > y * bh) expected.insert(plan.keyOf(i).name());
  }
  ASSERT_FALSE(expected.empty());
  EXPECT_LT(expected.size(), static_cast<std::size_t>(plan.tileCount()));
  auto report = nlohmann::json::parse(test::readText(out / "report.json"));
  std::set<std::string> failed;
  for (auto& f : report["tiles"]["failed"]) {
    failed.insert(f["tile"].get<std::string>());
    EXPECT_NE(f["reason"].get<std::string>().find("dsm_deflate.tif"), std::string::npos) << f.dump();
    EXPECT_NE(f["reason"].get<std::string>().find("tile " + f["tile"].get<std::string>()), std::string::npos);
  }
  EXPECT_EQ(failed, expected);
  for (const auto& name : expected) EXPECT_FALSE(fs::exists(out / "tiles" / (name + ".obj"))) << name;
  EXPECT_TRUE(fs::exists(out / "tiles" / "0_0.obj"));
}


// 3D Tiles: the parents are made from the leaves inside the graph, so a
// resumed run (whose finished leaves are computed again, not written again)
// and any thread count give the same bytes, tileset and parents included.
TEST(Robustness, TilesetResumesAndIsIdenticalForAnyThreadCount) {
  const std::string lod = " --formats obj,3dtiles";
  // The outputs but index.html (its title is the folder's name).
  auto same = [](std::map<std::string, std::string> a, std::map<std::string, std::string> b, const std::string& what) {
    a.erase("index.html");
    b.erase("index.html");
    ASSERT_EQ(a.size(), b.size()) << what;
    for (const auto& [name, bytes] : a) EXPECT_TRUE(b[name] == bytes) << name << " differs: " << what;
  };
  fs::path refDir = test::tempDir("robust_lod_reference");
  ASSERT_EQ(test::runLandmesh(runArgs(refDir) + lod + " --threads 2").exitCode, 0);
  const auto ref = outputs(refDir);
  ASSERT_TRUE(ref.count("tileset.json"));
  ASSERT_TRUE(ref.count("tiles/lod1/0_0.glb"));
  fs::path one = test::tempDir("robust_lod_one");
  ASSERT_EQ(test::runLandmesh(runArgs(one) + lod + " --threads 1").exitCode, 0);
  same(outputs(one), ref, "1 thread");
  // A 24 KB file size limit fails the larger leaves: no tileset, exit 1;
  // --resume completes it.
  fs::path out = test::tempDir("robust_lod_ulimit");
  const std::string cmd = "bash -c 'ulimit -f 24; " + std::string(LANDMESH_BINARY) + " " + runArgs(out) + lod +
                          "' 2>/dev/null";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 1);
  EXPECT_FALSE(fs::exists(out / "tileset.json"));
  auto resumed = test::runLandmesh(runArgs(out) + lod + " --resume");
  ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
  same(outputs(out), ref, "resumed");
}

}  // namespace
}  // namespace landmesh
