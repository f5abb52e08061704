// Sharded runs through the command line: shards in any order or all at once,
// then `landmesh finish`, give the bytes of a one-machine run; bad shards and
// differing options are refused in one line; a killed shard resumes to the
// same bytes; a finished shard does nothing; a second copy of a running
// shard (or of a one-machine run) is refused naming the first; a failing
// shard leaves the others intact and finish names it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "landmesh/io/run_lock.hpp"
#include "landmesh/synth/town_generator.hpp"
#include "test_support.hpp"
#include "town_scene.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

const fs::path& scene() {
  static const fs::path dir = test::writeTownScene("shard_scene", 900, 700, 5, 0.01);
  return dir;
}

// 8 x 6 tiles of 128 px, textured, with levels of detail.
std::string runArgs(const fs::path& out) {
  return "run --quiet --tile-size 128 --overlap 4 --formats vrml,obj,3dtiles --dsm " + (scene() / "dsm.tif").string() +
         " --ortho " + (scene() / "ortho.tif").string() + " --out " + out.string();
}

std::string shardArgs(const fs::path& out, int k, int n) {
  return runArgs(out) + " --threads 1 --shard " + std::to_string(k) + "/" + std::to_string(n);
}

// Every output file but report.json and the bookkeeping.
std::map<std::string, std::string> outputs(const fs::path& out) {
  std::map<std::string, std::string> m;
  for (auto& [name, bytes] : test::folderFiles(out, {"report.json", ".landmesh"})) m[name] = bytes;
  return m;
}

// report.json without what says how the run went rather than what it made.
nlohmann::json reportFigures(const fs::path& out) {
  nlohmann::json r = nlohmann::json::parse(test::readText(out / "report.json"));
  for (const char* key : {"command", "seconds", "peak_rss_mb", "shards"}) r.erase(key);
  r["options"].erase("threads");
  r["options"].erase("dense_tiles");
  for (const char* key : {"max_waiting_for_neighbours", "max_waiting_mb", "spilled"}) r["tiles"].erase(key);
  for (auto& level : r["lod_levels"]) level.erase("thread_seconds");
  r["inputs"]["dsm"].erase("path");
  r["inputs"]["ortho"].erase("path");
  return r;
}

struct Reference {
  std::map<std::string, std::string> files;
  nlohmann::json report;
};

const Reference& reference() {
  static const Reference ref = [] {
    const fs::path out = test::tempDir("shard_reference") / "out";
    const auto r = test::runLandmesh(runArgs(out));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return Reference{outputs(out), reportFigures(out)};
  }();
  return ref;
}

int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expectReferenceBytes(const fs::path& out, const std::string& what) {
  const Reference& ref = reference();
  const auto got = outputs(out);
  ASSERT_EQ(got.size(), ref.files.size()) << what;
  for (const auto& [name, bytes] : ref.files) {
    auto it = got.find(name);
    ASSERT_NE(it, got.end()) << what << ": " << name << " missing";
    EXPECT_TRUE(it->second == bytes) << what << ": " << name << " differs from the one-machine run";
  }
  EXPECT_EQ(reportFigures(out), ref.report) << what;
  const nlohmann::json report = nlohmann::json::parse(test::readText(out / "report.json"));
  EXPECT_TRUE(report["shards"].is_array()) << what;
}

int64_t sum(const nlohmann::json& shards, const char* key) {
  int64_t s = 0;
  for (const auto& shard : shards) s += shard[key].get<int64_t>();
  return s;
}

TEST(ShardRun, ShardsInAnyOrderOrAllAtOnceGiveTheOneMachineBytes) {
  ASSERT_GT(reference().files.size(), 150u);
  {
    const fs::path out = test::tempDir("shard_sequential") / "out";
    for (int k : {3, 1, 0, 2}) {
      const auto r = test::runLandmesh(shardArgs(out, k, 4));
      ASSERT_EQ(r.exitCode, 0) << r.err;
      EXPECT_FALSE(fs::exists(out / "scene.wrl"));  // only finish writes the scene-wide files
    }
    const auto f = test::runLandmesh("finish --quiet --out " + out.string());
    ASSERT_EQ(f.exitCode, 0) << f.err;
    expectReferenceBytes(out, "4 shards in the order 3, 1, 0, 2");
    // Each shard's time and host.
    const nlohmann::json shards = nlohmann::json::parse(test::readText(out / "report.json"))["shards"];
    ASSERT_EQ(shards.size(), 4u);
    EXPECT_EQ(sum(shards, "tiles"), 48);
    for (const auto& s : shards) {
      EXPECT_EQ(s["host"], hostName());
      EXPECT_GT(s["seconds"].get<double>(), 0.0);
    }
    // Shards that ran after a neighbour read its parked seams instead of meshing its tiles.
    EXPECT_GT(sum(shards, "halo_read"), 0);
  }
  for (int n : {4, 7}) {
    const fs::path out = test::tempDir("shard_concurrent_" + std::to_string(n)) / "out";
    std::vector<pid_t> pids;
    for (int k = 0; k < n; ++k) pids.push_back(test::spawnLandmesh(shardArgs(out, k, n)));
    for (pid_t pid : pids) ASSERT_EQ(waitExit(pid), 0);
    const auto f = test::runLandmesh("finish --quiet --out " + out.string());
    ASSERT_EQ(f.exitCode, 0) << f.err;
    expectReferenceBytes(out, std::to_string(n) + " shards at once");
  }
  {
    const fs::path out = test::tempDir("shard_single") / "out";
    ASSERT_EQ(test::runLandmesh(shardArgs(out, 0, 1)).exitCode, 0);
    ASSERT_EQ(test::runLandmesh("finish --quiet --threads 1 --out " + out.string()).exitCode, 0);
    expectReferenceBytes(out, "a single shard");
  }
}

void expectOneLine(const test::CommandResult& r, int code, const std::string& needle, const std::string& what) {
  EXPECT_EQ(r.exitCode, code) << what << ": " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << what << ": " << r.err << "(looked for: " << needle << ")";
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
}

TEST(ShardRun, BadShardsAndDifferingOptionsAreRefusedInOneLine) {
  const fs::path out = test::tempDir("shard_bad") / "out";
  for (const char* bad : {"4/4", "1/0", "x", "-1/3", "100/100"})
    expectOneLine(test::runLandmesh(runArgs(out) + " --shard " + bad), 2, "--shard", bad);
  expectOneLine(test::runLandmesh("run --shard auto/4 --dsm x --out y"), 2, "SLURM_ARRAY_TASK_ID", "auto");
  EXPECT_FALSE(fs::exists(out / "tiles"));  // refused before any work
  expectOneLine(test::runLandmesh("finish --out " + out.string()), 2, "holds no sharded run", "finish, nothing");
  ASSERT_EQ(test::runLandmesh(shardArgs(out, 0, 4)).exitCode, 0);
  std::string otherTiles = shardArgs(out, 1, 4);
  otherTiles.replace(otherTiles.find("--tile-size 128"), 15, "--tile-size 256");
  expectOneLine(test::runLandmesh(otherTiles), 2, "--tile-size 256 differs from the other shards' 128", "tile size");
  expectOneLine(test::runLandmesh(shardArgs(out, 1, 4) + " --max-error 0.3"), 2, "--max-error 0.3 differs",
                "max error");
  expectOneLine(test::runLandmesh(shardArgs(out, 1, 8)), 2, "into 4 shards", "shard count");
  // Options that do not change bytes may differ (machines differ).
  EXPECT_EQ(test::runLandmesh(shardArgs(out, 1, 4) + " --dense-tiles 3 --park-mb 1").exitCode, 0);
  // finish before every shard ran: refused, the missing ones named, nothing written.
  expectOneLine(test::runLandmesh("finish --out " + out.string()), 2, "shards 2 and 3 never ran", "finish, 2 of 4");
  for (const char* name : {"scene.wrl", "report.json", "tileset.json", "preview.png", "index.html"})
    EXPECT_FALSE(fs::exists(out / name)) << name;
  // A one-machine --resume into a sharded folder, and a shard into a one-machine run's folder.
  expectOneLine(test::runLandmesh(runArgs(out) + " --resume"), 2, "holds a sharded run", "one-machine resume");
  const fs::path single = test::tempDir("shard_into_single") / "out";
  ASSERT_EQ(test::runLandmesh(runArgs(single)).exitCode, 0);
  expectOneLine(test::runLandmesh(shardArgs(single, 0, 4)), 2, "holds a one-machine run", "shard into one-machine");
}

TEST(ShardRun, AKilledShardResumesToTheSameBytes) {
  const fs::path base = test::tempDir("shard_kill_base") / "out";
  for (int k : {0, 1, 3}) ASSERT_EQ(test::runLandmesh(shardArgs(base, k, 4)).exitCode, 0);
  // How long shard 2 takes, to spread the kills over it.
  const fs::path timing = test::tempDir("shard_kill_timing") / "out";
  fs::copy(base, timing, fs::copy_options::recursive);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(test::runLandmesh(shardArgs(timing, 2, 4)).exitCode, 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(26);
  int killed = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const fs::path out = test::tempDir("shard_kill_" + std::to_string(trial)) / "out";
    fs::copy(base, out, fs::copy_options::recursive);
    const pid_t pid = test::spawnLandmesh(shardArgs(out, 2, 4) + " --resume");
    std::this_thread::sleep_for(std::chrono::duration<double>(std::uniform_real_distribution<double>(0.05, 0.9)(rng) * seconds));
    kill(pid, SIGKILL);
    killed += waitExit(pid) == -1;
    const auto early = test::runLandmesh("finish --out " + out.string());
    if (early.exitCode != 0) {  // unless the kill came after the shard was complete
      EXPECT_EQ(early.exitCode, 2) << early.err;
      EXPECT_NE(early.err.find("shard 2 "), std::string::npos) << early.err;
      EXPECT_FALSE(fs::exists(out / "scene.wrl"));
    }
    const auto resumed = test::runLandmesh(shardArgs(out, 2, 4) + " --resume");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    ASSERT_EQ(test::runLandmesh("finish --quiet --out " + out.string()).exitCode, 0);
    expectReferenceBytes(out, "trial " + std::to_string(trial));
  }
  EXPECT_GE(killed, 3) << "most kills should land while the shard runs";
}

// Waits until a process holds the lock `file` (at most 30 s).
bool waitForLock(const fs::path& file) {
  for (int i = 0; i < 3000; ++i) {
    if (RunLock::isLocked(file, nullptr)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(ShardRun, AFinishedShardDoesNothingAndASecondCopyOfARunningOneIsRefused) {
  const fs::path out = test::tempDir("shard_twice") / "out";
  ASSERT_EQ(test::runLandmesh(shardArgs(out, 0, 4)).exitCode, 0);
  const auto stamp = fs::last_write_time(out / ".landmesh" / "shards" / "0" / "state.json");
  const auto tile = fs::last_write_time(out / "tiles" / "0_0.obj");
  const auto again = test::runLandmesh(shardArgs(out, 0, 4));
  EXPECT_EQ(again.exitCode, 0) << again.err;
  EXPECT_NE(again.err.find("already complete"), std::string::npos) << again.err;
  EXPECT_EQ(fs::last_write_time(out / ".landmesh" / "shards" / "0" / "state.json"), stamp);
  EXPECT_EQ(fs::last_write_time(out / "tiles" / "0_0.obj"), tile);

  // The first copy is held (SIGSTOP) once it has its lock, so that it
  // cannot finish before the twin asks for the lock however loaded the
  // machine is; the lock stays held while it is stopped.
  const pid_t first = test::spawnLandmesh(shardArgs(out, 1, 4));
  ASSERT_TRUE(waitForLock(out / ".landmesh" / "shards" / "1" / "lock"));
  kill(first, SIGSTOP);
  const auto twin = test::runLandmesh(shardArgs(out, 1, 4));
  kill(first, SIGCONT);
  expectOneLine(twin, 2, "shard 1 is already running (pid " + std::to_string(first) + " on host " + hostName() + ")",
                "twin shard");
  EXPECT_EQ(waitExit(first), 0);
  {
    // Nor may a one-machine run clear the folder under a running shard (here
    // this process holds shard 2's locks as a running shard does).
    RunLock folder, shard;
    fs::create_directories(out / ".landmesh" / "shards" / "2");
    ASSERT_TRUE(folder.tryLock(out / ".landmesh" / "lock", RunLock::Mode::kShared).isOk());
    ASSERT_TRUE(shard.tryLock(out / ".landmesh" / "shards" / "2" / "lock", RunLock::Mode::kExclusive).isOk());
    ASSERT_TRUE(folder.held() && shard.held());
    expectOneLine(test::runLandmesh(runArgs(out)), 2,
                  "shards of a sharded run are writing into " + out.string() + " (shard 2 (pid " +
                      std::to_string(getpid()),
                  "one-machine over shards");
    expectOneLine(test::runLandmesh("finish --out " + out.string()), 2, "shards of a sharded run are writing",
                  "finish while shards run");
  }

  // Two one-machine runs into one folder: the second is refused, naming the first.
  const fs::path single = test::tempDir("shard_twice_single") / "out";
  const pid_t run = test::spawnLandmesh(runArgs(single));
  ASSERT_TRUE(waitForLock(single / ".landmesh" / "lock"));
  kill(run, SIGSTOP);  // held, as above
  const auto twinRun = test::runLandmesh(runArgs(single));
  kill(run, SIGCONT);
  expectOneLine(twinRun, 2, "another landmesh process (pid " + std::to_string(run) + " on host " + hostName() + ")",
                "twin one-machine run");
  EXPECT_EQ(waitExit(run), 0);
  EXPECT_EQ(outputs(single), reference().files);
}

TEST(ShardRun, AFailingShardLeavesTheOthersIntactAndFinishNamesIt) {
  const fs::path out = test::tempDir("shard_fail") / "out";
  // A folder where one of the tiles must go: its rename fails.
  fs::create_directories(out / ".landmesh");
  fs::create_directories(out / "tiles" / "0_7.obj");
  int failedShard = -1;
  for (int k = 0; k < 4; ++k) {
    const auto r = test::runLandmesh(shardArgs(out, k, 4));
    if (r.exitCode == 1) {
      failedShard = k;
      EXPECT_NE(r.err.find("0_7"), std::string::npos) << r.err;
    } else {
      EXPECT_EQ(r.exitCode, 0) << r.err;
    }
  }
  ASSERT_GE(failedShard, 0);
  const auto f = test::runLandmesh("finish --out " + out.string());
  expectOneLine(f, 2, "shard " + std::to_string(failedShard) + " failed (", "finish after a failure");
  EXPECT_NE(f.err.find("0_7"), std::string::npos) << f.err;
  EXPECT_FALSE(fs::exists(out / "report.json"));
  fs::remove_all(out / "tiles" / "0_7.obj");
  ASSERT_EQ(test::runLandmesh(shardArgs(out, failedShard, 4) + " --resume").exitCode, 0);
  ASSERT_EQ(test::runLandmesh("finish --quiet --out " + out.string()).exitCode, 0);
  expectReferenceBytes(out, "after the failed shard was run again");
}

}  // namespace
}  // namespace landmesh
