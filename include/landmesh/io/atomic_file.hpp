// Atomic output: every file is written under a temporary name inside the
// run's bookkeeping folder (DIR/.landmesh/tmp) and renamed into place, so a
// file with its final name is always complete.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "landmesh/core/status.hpp"

namespace landmesh {

// Writes `data` to `tmpDir/<name>.<unique>.tmp`, then renames it to `path`
// (same file system). kRuntime naming `path` on any failure (open, short
// write, disk full, rename); the temporary file is removed then.
Status writeFileAtomic(const std::filesystem::path& path, const std::filesystem::path& tmpDir, std::string_view data);

}  // namespace landmesh
