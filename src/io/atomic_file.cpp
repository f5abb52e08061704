#include "landmesh/io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <unistd.h>

namespace landmesh {

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path, const std::filesystem::path& tmpDir)
    : path_(std::move(path)) {
  static std::atomic<unsigned long> counter{0};
  tmp_ = tmpDir / (path_.filename().string() + "." + std::to_string(::getpid()) + "." + std::to_string(counter++) + ".tmp");
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) status_ = fail("open", errno);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (committed_) return;
  if (file_) std::fclose(file_);
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

Status AtomicFileWriter::fail(const char* what, int err) {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
  status_ = Status::runtime(std::string("cannot write ") + path_.string() + ": " + what + ": " + std::strerror(err ? err : EIO));
  return status_;
}

Status AtomicFileWriter::append(std::string_view data) {
  if (!status_.isOk() || data.empty()) return status_;
  errno = 0;
  if (std::fwrite(data.data(), 1, data.size(), file_) != data.size()) return fail("write", errno);
  return status_;
}

Status AtomicFileWriter::commit() {
  if (!status_.isOk()) return status_;
  if (std::fflush(file_) != 0) return fail("flush", errno);
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) return fail("close", errno);
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) return fail("rename", errno);
  committed_ = true;
  return status_;
}

Status AtomicFileWriter::commitIfChanged(bool* written) {
  *written = false;
  if (!status_.isOk()) return status_;
  if (std::fflush(file_) != 0) return fail("flush", errno);
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) return fail("close", errno);
  std::string mine, theirs;
  std::error_code ec;
  if (std::filesystem::file_size(path_, ec) == std::filesystem::file_size(tmp_, ec) && !ec &&
      readFile(path_, &theirs).isOk() && readFile(tmp_, &mine).isOk() && mine == theirs) {
    std::filesystem::remove(tmp_, ec);
    committed_ = true;
    return status_;
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) return fail("rename", errno);
  committed_ = true;
  *written = true;
  return status_;
}

Status writeFileAtomic(const std::filesystem::path& path, const std::filesystem::path& tmpDir, std::string_view data) {
  AtomicFileWriter w(path, tmpDir);
  LANDMESH_RETURN_IF_ERROR(w.append(data));
  return w.commit();
}

Status writeFileIfChanged(const std::filesystem::path& path, const std::filesystem::path& tmpDir, std::string_view data,
                          bool* written) {
  if (written) *written = false;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  std::string old;
  if (!ec && size == data.size() && readFile(path, &old).isOk() && old == data) return Status::ok();
  if (written) *written = true;
  return writeFileAtomic(path, tmpDir, data);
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
