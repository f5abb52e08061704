// The output folder contract: DIR/tiles, DIR/.landmesh (bookkeeping and
// temporary files). A folder that holds anything but a previous landmesh
// run is refused unless forced, so a user's files are never overwritten.
#pragma once

#include <filesystem>

#include "landmesh/core/status.hpp"

namespace landmesh {

// Creates DIR/tiles and DIR/.landmesh/tmp. A previous run's outputs are
// removed first (a new run starts clean), except with `resume`, which keeps
// the tiles and the manifest and removes only what is rewritten at the end
// (report.json, scene.wrl) and stale temporary files. kBadInput naming
// --out when DIR is a file, or is non-empty and not a landmesh run and
// !force; kRuntime when a folder cannot be created.
Status prepareOutputFolder(const std::filesystem::path& dir, bool force, bool resume);

}  // namespace landmesh
