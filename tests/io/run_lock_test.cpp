#include "landmesh/io/run_lock.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "test_support.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

// Forks a child that takes `mode` on `file`, reports on the pipe whether it
// got it, then waits to be killed. Returns its pid.
pid_t lockInChild(const fs::path& file, RunLock::Mode mode, bool* gotIt) {
  int fds[2];
  EXPECT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    RunLock lock;
    const char c = lock.tryLock(file, mode).isOk() && lock.held() ? 'y' : 'n';
    if (write(fds[1], &c, 1) != 1) _exit(3);
    for (;;) pause();
  }
  close(fds[1]);
  char c = 0;
  EXPECT_EQ(read(fds[0], &c, 1), 1);
  close(fds[0]);
  *gotIt = c == 'y';
  return pid;
}

void killChild(pid_t pid) {
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

TEST(RunLock, ASecondExclusiveLockIsRefusedAndNamesTheHolder) {
  const fs::path dir = test::tempDir("run_lock_exclusive");
  RunLock first, second;
  ASSERT_TRUE(first.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  ASSERT_TRUE(first.held());
  ASSERT_TRUE(second.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  EXPECT_FALSE(second.held());
  EXPECT_EQ(second.otherOwner().pid, static_cast<long>(getpid()));
  EXPECT_EQ(second.otherOwner().host, hostName());
  EXPECT_EQ(second.otherOwner().text(), "pid " + std::to_string(getpid()) + " on host " + hostName());
  first.release();
  ASSERT_TRUE(second.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  EXPECT_TRUE(second.held());
}

TEST(RunLock, SharedHoldersCoexistAndExcludeAnExclusiveOne) {
  const fs::path dir = test::tempDir("run_lock_shared");
  RunLock a, b, x;
  ASSERT_TRUE(a.tryLock(dir / "lock", RunLock::Mode::kShared).isOk());
  ASSERT_TRUE(b.tryLock(dir / "lock", RunLock::Mode::kShared).isOk());
  EXPECT_TRUE(a.held());
  EXPECT_TRUE(b.held());
  ASSERT_TRUE(x.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  EXPECT_FALSE(x.held());
  EXPECT_TRUE(RunLock::isLocked(dir / "lock", nullptr));
  a.release();
  b.release();
  EXPECT_FALSE(RunLock::isLocked(dir / "lock", nullptr));
  ASSERT_TRUE(x.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  EXPECT_TRUE(x.held());
  // And an exclusive holder keeps shared ones out.
  ASSERT_TRUE(a.tryLock(dir / "lock", RunLock::Mode::kShared).isOk());
  EXPECT_FALSE(a.held());
}

TEST(RunLock, DiesWithItsProcessAndNeverGoesStale) {
  const fs::path dir = test::tempDir("run_lock_dies");
  bool got = false;
  const pid_t child = lockInChild(dir / "lock", RunLock::Mode::kExclusive, &got);
  ASSERT_TRUE(got);
  RunLock mine;
  ASSERT_TRUE(mine.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  EXPECT_FALSE(mine.held());
  EXPECT_EQ(mine.otherOwner().pid, static_cast<long>(child));
  LockOwner owner;
  EXPECT_TRUE(RunLock::isLocked(dir / "lock", &owner));
  EXPECT_EQ(owner.pid, static_cast<long>(child));
  killChild(child);  // SIGKILL: no destructor, no cleanup
  EXPECT_TRUE(fs::exists(dir / "lock"));
  EXPECT_FALSE(RunLock::isLocked(dir / "lock", nullptr));
  ASSERT_TRUE(mine.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  EXPECT_TRUE(mine.held());
}

TEST(RunLock, ClosingAnotherDescriptorOfTheFileKeepsTheLock) {
  // The trap of classic fcntl locks: any close() of the file by the holder
  // drops them. Open file description locks do not.
  const fs::path dir = test::tempDir("run_lock_close");
  RunLock lock;
  ASSERT_TRUE(lock.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  { std::ifstream peek(dir / "lock"); std::string line; std::getline(peek, line); EXPECT_NE(line.find("pid="), std::string::npos); }
  EXPECT_TRUE(RunLock::isLocked(dir / "lock", nullptr));  // opens and closes the file too
  bool got = true;
  const pid_t child = lockInChild(dir / "lock", RunLock::Mode::kExclusive, &got);
  EXPECT_FALSE(got);
  killChild(child);
}

TEST(RunLock, ASharedHolderClearsAGoneExclusiveHoldersName) {
  const fs::path dir = test::tempDir("run_lock_clear");
  {
    RunLock gone;
    ASSERT_TRUE(gone.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  }
  EXPECT_GT(readLockOwner(dir / "lock").pid, 0);
  RunLock shared, refused;
  ASSERT_TRUE(shared.tryLock(dir / "lock", RunLock::Mode::kShared).isOk());
  ASSERT_TRUE(refused.tryLock(dir / "lock", RunLock::Mode::kExclusive).isOk());
  EXPECT_FALSE(refused.held());
  EXPECT_EQ(refused.otherOwner().pid, 0);
  EXPECT_EQ(refused.otherOwner().text(), "another process");
}

TEST(RunLock, AFolderThatCannotHoldTheFileIsARuntimeErrorNamingIt) {
  RunLock lock;
  const Status s = lock.tryLock("/nonexistent-landmesh-folder/lock", RunLock::Mode::kExclusive);
  EXPECT_EQ(s.kind(), StatusKind::kRuntime);
  EXPECT_NE(s.message().find("/nonexistent-landmesh-folder/lock"), std::string::npos);
  EXPECT_FALSE(lock.held());
  EXPECT_FALSE(RunLock::isLocked("/nonexistent-landmesh-folder/lock", nullptr));
}

}  // namespace
}  // namespace landmesh
