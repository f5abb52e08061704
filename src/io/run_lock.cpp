#include "landmesh/io/run_lock.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace landmesh {
namespace {

struct flock wholeFile(short type) {
  struct flock fl;
  std::memset(&fl, 0, sizeof fl);
  fl.l_type = type;
  fl.l_whence = SEEK_SET;
  fl.l_start = 0;
  fl.l_len = 0;  // to the end, however long the file grows
  return fl;
}

// F_SETLK / F_GETLK, as open file description locks where the system has them.
int lockCommand(bool get) {
#ifdef F_OFD_SETLK
  return get ? F_OFD_GETLK : F_OFD_SETLK;
#else
  return get ? F_GETLK : F_SETLK;
#endif
}

int fcntlLock(int fd, bool get, struct flock* fl) {
  int rc = fcntl(fd, lockCommand(get), fl);
#ifdef F_OFD_SETLK
  if (rc != 0 && errno == EINVAL) {  // a kernel or file system without OFD locks
    fl->l_pid = 0;
    rc = fcntl(fd, get ? F_GETLK : F_SETLK, fl);
  }
#endif
  return rc;
}

}  // namespace

std::string LockOwner::text() const {
  if (pid <= 0 && host.empty()) return "another process";
  std::string s = pid > 0 ? "pid " + std::to_string(pid) : "a process";
  if (!host.empty()) s += " on host " + host;
  return s;
}

std::string hostName() {
  char name[256] = {0};
  if (gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

LockOwner readLockOwner(const std::filesystem::path& file) {
  LockOwner owner;
  std::ifstream in(file);
  std::string word;
  while (in >> word) {
    if (word.rfind("pid=", 0) == 0) owner.pid = std::atol(word.c_str() + 4);
    else if (word.rfind("host=", 0) == 0) owner.host = word.substr(5);
  }
  return owner;
}

RunLock::~RunLock() { release(); }

RunLock::RunLock(RunLock&& other) noexcept : fd_(other.fd_), other_(std::move(other.other_)) { other.fd_ = -1; }

RunLock& RunLock::operator=(RunLock&& other) noexcept {
  if (this != &other) {
    release();
    fd_ = other.fd_;
    other_ = std::move(other.other_);
    other.fd_ = -1;
  }
  return *this;
}

void RunLock::release() {
  if (fd_ < 0) return;
  struct flock fl = wholeFile(F_UNLCK);
  fcntlLock(fd_, false, &fl);
  ::close(fd_);
  fd_ = -1;
}

Status RunLock::tryLock(const std::filesystem::path& file, Mode mode) {
  release();
  other_ = LockOwner();
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Status::runtime("cannot open lock file " + file.string() + ": " + std::strerror(errno));
  struct flock fl = wholeFile(mode == Mode::kExclusive ? F_WRLCK : F_RDLCK);
  if (fcntlLock(fd, false, &fl) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EAGAIN || err == EACCES) {
      other_ = readLockOwner(file);
      return Status::ok();
    }
    if (err == ENOLCK)
      return Status::runtime("cannot lock " + file.string() +
                             ": the file system gives no record locks (an NFS mount without its lock manager?)");
    return Status::runtime("cannot lock " + file.string() + ": " + std::strerror(err));
  }
  fd_ = fd;
  // A shared holder clears an earlier exclusive holder's line (no exclusive
  // holder can be alive now), so that nobody is named who is gone.
  if (mode == Mode::kShared) {
    const int rc = ::ftruncate(fd_, 0);
    (void)rc;  // a courtesy, like the owner line
  }
  if (mode == Mode::kExclusive) {
    const std::string line = "pid=" + std::to_string(static_cast<long>(::getpid())) + " host=" + hostName() + "\n";
    // The owner line is only a courtesy to whoever is refused: a failure to
    // write it does not cost the lock.
    if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, line.data(), line.size(), 0) == static_cast<ssize_t>(line.size()))
      ::fsync(fd_);
  }
  return Status::ok();
}

bool RunLock::isLocked(const std::filesystem::path& file, LockOwner* owner) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct flock fl = wholeFile(F_WRLCK);
  const bool locked = fcntlLock(fd, true, &fl) == 0 && fl.l_type != F_UNLCK;
  ::close(fd);
  if (locked && owner) *owner = readLockOwner(file);
  return locked;
}

}  // namespace landmesh
