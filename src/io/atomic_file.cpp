#include "landmesh/io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <unistd.h>

namespace landmesh {

Status writeFileAtomic(const std::filesystem::path& path, const std::filesystem::path& tmpDir, std::string_view data) {
  static std::atomic<unsigned long> counter{0};
  const std::filesystem::path tmp =
      tmpDir / (path.filename().string() + "." + std::to_string(::getpid()) + "." + std::to_string(counter++) + ".tmp");
  auto fail = [&](const char* what, int err) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return Status::runtime(std::string("cannot write ") + path.string() + ": " + what + ": " + std::strerror(err));
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return fail("open", errno);
  const std::size_t written = data.empty() ? 0 : std::fwrite(data.data(), 1, data.size(), f);
  int err = errno;
  if (written != data.size()) {
    std::fclose(f);
    return fail("write", err ? err : EIO);
  }
  if (std::fflush(f) != 0) {
    err = errno;
    std::fclose(f);
    return fail("flush", err);
  }
  if (std::fclose(f) != 0) return fail("close", errno);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return fail("rename", errno);
  return Status::ok();
}

}  // namespace landmesh
