// RunLock: one writer per output folder (or per shard), enforced by the
// operating system.
//
// The lock is an fcntl record lock over the whole of a small file (for
// landmesh, DIR/.landmesh/lock and DIR/.landmesh/shards/K/lock). It belongs
// to the open file, not to a name on disk, so it dies with the process that
// holds it, however that process ends (kill -9, out of memory, a node that
// reboots): no stale lock is ever left to clean up, and a lock file that
// stays on disk means nothing by itself.
//
// Why fcntl and not flock: on NFS, fcntl locks go through the lock manager
// (NLM for NFSv3, the server's lock state for NFSv4), so two machines that
// share the folder see each other's locks; flock is only emulated on top of
// them by Linux NFS clients and stays local to one machine on mounts with
// local_lock=flock (and on other systems' clients). Lustre honours fcntl
// locks across nodes when mounted with -o flock. When the client machine
// itself dies, the NFS server frees its locks when the client's lease or
// the lock manager's grace period ends (about 90 s by default).
//
// Where the system has them (Linux >= 3.15), open file description locks
// (F_OFD_SETLK) are used: they are fcntl locks that are not dropped when the
// process closes some other descriptor of the same file, and that also
// exclude a second lock taken from the same process (tests rely on it);
// elsewhere classic process-owned fcntl locks.
//
// An exclusive holder writes "pid=P host=H" into the file (flushed), so
// that whoever is refused can name it. Shared holders empty the file (the
// line of an exclusive holder that has gone) and write nothing.
#pragma once

#include <filesystem>
#include <string>

#include "landmesh/core/status.hpp"

namespace landmesh {

// The process that holds a lock, as its lock file says.
struct LockOwner {
  long pid = 0;      // 0: unknown (a shared holder, or caught before it wrote)
  std::string host;  // empty: unknown
  // "pid 1234 on host node7" (or as much of it as is known, "another process" when nothing is).
  std::string text() const;
};

// This machine's host name (as the lock file records it).
std::string hostName();

class RunLock {
 public:
  enum class Mode { kExclusive, kShared };

  RunLock() = default;
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  RunLock(RunLock&& other) noexcept;
  RunLock& operator=(RunLock&& other) noexcept;

  // Tries to take the lock on `file` without waiting (the file is created
  // if absent; its folder must exist). ok with held() when taken; ok with
  // !held() when another process holds a conflicting lock, otherOwner()
  // then saying who. kRuntime naming the file when it cannot be opened or
  // its file system refuses record locks (ENOLCK: an NFS mount without its
  // lock manager).
  Status tryLock(const std::filesystem::path& file, Mode mode);
  bool held() const { return fd_ >= 0; }
  const LockOwner& otherOwner() const { return other_; }
  // Gives the lock back (also done by the destructor).
  void release();

  // Whether a process holds a lock on `file` now (without taking it), and
  // who when it is an exclusive holder. False when the file does not exist.
  static bool isLocked(const std::filesystem::path& file, LockOwner* owner);

 private:
  int fd_ = -1;
  LockOwner other_;
};

// Reads the owner line of a lock file ("pid=P host=H"); empty when absent.
LockOwner readLockOwner(const std::filesystem::path& file);

}  // namespace landmesh
