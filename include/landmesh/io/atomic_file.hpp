// Atomic output: every file is written under a temporary name inside the
// run's bookkeeping folder (DIR/.landmesh/tmp) and renamed into place, so a
// file with its final name is always complete.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "landmesh/core/status.hpp"

namespace landmesh {

// Writes `data` to `tmpDir/<name>.<unique>.tmp`, then renames it to `path`
// (same file system). kRuntime naming `path` on any failure (open, short
// write, disk full, rename); the temporary file is removed then.
Status writeFileAtomic(const std::filesystem::path& path, const std::filesystem::path& tmpDir, std::string_view data);

// A fast 64-bit checksum of `data` (not cryptographic): detects truncated,
// altered or swapped output files when a run is resumed.
uint64_t checksum64(std::string_view data);

// Reads a whole file. kRuntime naming the file when it cannot be read.
Status readFile(const std::filesystem::path& path, std::string* data);

}  // namespace landmesh
