// Atomic output: every file is written under a temporary name inside the
// run's bookkeeping folder (DIR/.landmesh/tmp) and renamed into place, so a
// file with its final name is always complete.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "landmesh/core/status.hpp"

namespace landmesh {

// A file written in pieces under `tmpDir/<name>.<unique>.tmp` and renamed
// to `path` (same file system) by commit(); destroyed uncommitted, it
// removes the temporary file. Every failure (open, short write, disk full,
// close, rename) is kRuntime naming `path`, and sticks: later calls return
// it, and the temporary file is removed.
class AtomicFileWriter {
 public:
  AtomicFileWriter(std::filesystem::path path, const std::filesystem::path& tmpDir);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();
  Status append(std::string_view data);
  Status commit();
  // Like commit(), but when `path` already holds exactly these bytes the
  // temporary file is removed instead and `path` is left alone (its
  // modification time too): *written says which.
  Status commitIfChanged(bool* written);

 private:
  Status fail(const char* what, int err);
  std::filesystem::path path_, tmp_;
  std::FILE* file_ = nullptr;
  Status status_;
  bool committed_ = false;
};

// Writes `data` to `path` through an AtomicFileWriter.
Status writeFileAtomic(const std::filesystem::path& path, const std::filesystem::path& tmpDir, std::string_view data);
// The same, unless `path` already holds exactly `data`: then nothing is
// written (--update leaves unchanged files untouched). *written (when not
// null) says which.
Status writeFileIfChanged(const std::filesystem::path& path, const std::filesystem::path& tmpDir, std::string_view data,
                          bool* written = nullptr);

// A fast 64-bit checksum of `data` (not cryptographic): detects truncated,
// altered or swapped output files when a run is resumed.
uint64_t checksum64(std::string_view data);

// Reads a whole file. kRuntime naming the file when it cannot be read.
Status readFile(const std::filesystem::path& path, std::string* data);

}  // namespace landmesh
