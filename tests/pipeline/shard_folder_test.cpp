#include "landmesh/pipeline/shard_folder.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test_support.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

nlohmann::json record(int shards, int tileSize) {
  return {{"version", "9.9.9"},
          {"shards", shards},
          {"options",
           {{"--dsm", {{"path", "/data/dsm.tif"}, {"bytes", 100}, {"mtime", 5}}}, {"--tile-size", tileSize}}}};
}

fs::path freshFolder(const std::string& name) {
  const fs::path dir = test::tempDir(name);
  fs::create_directories(dir / ".landmesh" / "tmp");
  return dir;
}

TEST(ShardFolder, TheFirstShardRecordsTheRunAndTheOthersMustAgree) {
  const fs::path dir = freshFolder("shard_record");
  const fs::path tmp = dir / ".landmesh" / "tmp";
  ASSERT_TRUE(recordShardedRun(dir, tmp, record(4, 512), "--shard 0/4").isOk());
  ASSERT_TRUE(recordShardedRun(dir, tmp, record(4, 512), "--shard 1/4").isOk());
  Status s = recordShardedRun(dir, tmp, record(4, 256), "--shard 2/4");
  EXPECT_EQ(s.kind(), StatusKind::kBadInput);
  EXPECT_EQ(s.message().rfind("--shard 2/4: --tile-size 256 differs from the other shards' 512", 0), 0u) << s.message();
  EXPECT_EQ(s.message().find('\n'), std::string::npos);
  s = recordShardedRun(dir, tmp, record(8, 512), "--shard 2/8");
  EXPECT_NE(s.message().find("into 4 shards"), std::string::npos) << s.message();
  nlohmann::json otherInput = record(4, 512);
  otherInput["options"]["--dsm"]["mtime"] = 6;
  s = recordShardedRun(dir, tmp, otherInput, "--shard 3/4");
  EXPECT_NE(s.message().find("--dsm /data/dsm.tif differs"), std::string::npos) << s.message();
  nlohmann::json otherVersion = record(4, 512);
  otherVersion["version"] = "9.9.10";
  s = recordShardedRun(dir, tmp, otherVersion, "--shard 3/4");
  EXPECT_NE(s.message().find("landmesh 9.9.9"), std::string::npos) << s.message();
  nlohmann::json back;
  ASSERT_TRUE(readShardedRun(dir, &back).isOk());
  EXPECT_EQ(back, record(4, 512));
  // No temporary file is left behind.
  EXPECT_TRUE(fs::is_empty(tmp));
}

TEST(ShardFolder, ShardsRacingToRecordAgreeOnOneWinner) {
  const fs::path dir = freshFolder("shard_record_race");
  std::vector<pid_t> children;
  for (int i = 0; i < 8; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      const Status s = recordShardedRun(dir, dir / ".landmesh" / "tmp", record(4, i % 2 ? 256 : 512), "--shard 0/4");
      _exit(s.isOk() ? 0 : s.exitCode() == 2 ? 2 : 1);
    }
    children.push_back(pid);
  }
  int ok[2] = {0, 0}, refused[2] = {0, 0};
  for (int i = 0; i < 8; ++i) {
    int status = 0;
    waitpid(children[static_cast<std::size_t>(i)], &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_NE(WEXITSTATUS(status), 1);
    // (Not `(c ? ok : refused)[i % 2]++`: GCC 12 with -fsanitize=address
    // compiles that to an update of the wrong element.)
    if (WEXITSTATUS(status) == 0)
      ++ok[i % 2];
    else
      ++refused[i % 2];
  }
  nlohmann::json winner;
  ASSERT_TRUE(readShardedRun(dir, &winner).isOk());
  const int w = winner["options"]["--tile-size"] == 256 ? 1 : 0;
  EXPECT_EQ(ok[w], 4);
  EXPECT_EQ(refused[w], 0);
  EXPECT_EQ(ok[1 - w], 0);
  EXPECT_EQ(refused[1 - w], 4);
}

TEST(ShardFolder, AFolderWithoutAShardedRunIsBadInput) {
  const fs::path dir = freshFolder("shard_none");
  nlohmann::json r;
  const Status s = readShardedRun(dir, &r);
  EXPECT_EQ(s.kind(), StatusKind::kBadInput);
  EXPECT_NE(s.message().find("holds no sharded run"), std::string::npos);
}

ShardState state(int k, int n, ShardState::Phase phase) {
  ShardState s;
  s.index = k;
  s.count = n;
  s.phase = phase;
  s.host = "node" + std::to_string(k);
  s.pid = 100 + k;
  s.started = "2026-01-01 00:00:00";
  s.seconds = 1.5;
  s.tiles = 36;
  s.figures = {{"spilled", 0}};
  if (phase == ShardState::Phase::kFailed) s.error = "tile 3_4: cannot read dsm.tif";
  return s;
}

TEST(ShardFolder, StatesRoundTripWithTheirParents) {
  const fs::path dir = freshFolder("shard_state");
  const ShardPaths paths = ShardPaths::of(dir, 3);
  ASSERT_TRUE(paths.create().isOk());
  ShardState s = state(3, 4, ShardState::Phase::kComplete);
  TileResult parent;
  parent.key = {1, 2};
  parent.trianglesOut = 77;
  parent.zmin = -1.25;
  parent.zmax = 0.1 + 0.2;  // not a short decimal: must come back with the same bits
  parent.error.max = 0.5;
  parent.files = {{"lod1/1_2.glb", 12345}};
  s.parents.emplace_back(1, parent);
  ASSERT_TRUE(writeShardState(paths, s).isOk());
  ShardState back;
  ASSERT_TRUE(readShardState(paths, &back).isOk());
  EXPECT_EQ(shardStateToJson(back), shardStateToJson(s));
  ASSERT_EQ(back.parents.size(), 1u);
  EXPECT_EQ(back.parents[0].first, 1);
  EXPECT_EQ(back.parents[0].second.zmax, 0.1 + 0.2);
  EXPECT_EQ(back.parents[0].second.files, parent.files);
  EXPECT_EQ(paths.seamFile({2, 5}), paths.seams / "2_5.seam");
}

TEST(ShardFolder, FinishIsRefusedNamingEveryShardThatIsNotComplete) {
  const fs::path dir = freshFolder("shard_check");
  const int n = 6;
  // 0 and 3 complete, 1 failed, 2 stopped (state "running", nobody holds its lock),
  // 4 running now (its lock held), 5 never ran.
  for (int k : {0, 1, 2, 3, 4}) ASSERT_TRUE(ShardPaths::of(dir, k).create().isOk());
  ASSERT_TRUE(writeShardState(ShardPaths::of(dir, 0), state(0, n, ShardState::Phase::kComplete)).isOk());
  ASSERT_TRUE(writeShardState(ShardPaths::of(dir, 3), state(3, n, ShardState::Phase::kComplete)).isOk());
  ASSERT_TRUE(writeShardState(ShardPaths::of(dir, 1), state(1, n, ShardState::Phase::kFailed)).isOk());
  ASSERT_TRUE(writeShardState(ShardPaths::of(dir, 2), state(2, n, ShardState::Phase::kRunning)).isOk());
  ASSERT_TRUE(writeShardState(ShardPaths::of(dir, 4), state(4, n, ShardState::Phase::kRunning)).isOk());
  RunLock running;
  ASSERT_TRUE(running.tryLock(ShardPaths::of(dir, 4).lock, RunLock::Mode::kExclusive).isOk());
  std::vector<ShardState> states;
  const Status s = checkShardsComplete(dir, n, &states);
  EXPECT_EQ(s.kind(), StatusKind::kBadInput);
  const std::string& m = s.message();
  EXPECT_EQ(m.find('\n'), std::string::npos);
  EXPECT_NE(m.find("shard 1 failed (tile 3_4: cannot read dsm.tif)"), std::string::npos) << m;
  EXPECT_NE(m.find("shard 4 still running (pid " + std::to_string(getpid())), std::string::npos) << m;
  EXPECT_NE(m.find("shard 2 stopped before finishing"), std::string::npos) << m;
  EXPECT_NE(m.find("shard 5 never ran"), std::string::npos) << m;
  EXPECT_EQ(m.find("shard 0"), std::string::npos) << m;
  EXPECT_EQ(describeRunningShard(dir), "shard 4 (pid " + std::to_string(getpid()) + " on host " + hostName() + ")");
  running.release();
  EXPECT_EQ(describeRunningShard(dir), "");
  // All complete: the states come back.
  for (int k : {1, 2, 4, 5}) {
    ASSERT_TRUE(ShardPaths::of(dir, k).create().isOk());
    ASSERT_TRUE(writeShardState(ShardPaths::of(dir, k), state(k, n, ShardState::Phase::kComplete)).isOk());
  }
  ASSERT_TRUE(checkShardsComplete(dir, n, &states).isOk());
  ASSERT_EQ(states.size(), 6u);
  EXPECT_EQ(states[5].host, "node5");
}

}  // namespace
}  // namespace landmesh
