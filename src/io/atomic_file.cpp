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

uint64_t checksum64(std::string_view data) {
  // FNV-1a over 8-byte words with a final avalanche (splitmix64).
  uint64_t h = 0xcbf29ce484222325ull ^ data.size();
  std::size_t i = 0;
  for (; i + 8 <= data.size(); i += 8) {
    uint64_t w;
    std::memcpy(&w, data.data() + i, 8);
    h = (h ^ w) * 0x100000001b3ull;
    h ^= h >> 29;
  }
  for (; i < data.size(); ++i) h = (h ^ static_cast<unsigned char>(data[i])) * 0x100000001b3ull;
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  h ^= h >> 31;
  return h;
}

Status readFile(const std::filesystem::path& path, std::string* data) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status::runtime("cannot read " + path.string() + ": " + std::strerror(errno));
  data->clear();
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data->append(buf, n);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) return Status::runtime("cannot read " + path.string() + ": read error");
  return Status::ok();
}

}  // namespace landmesh
