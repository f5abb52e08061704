#include "output_folder.hpp"

namespace landmesh {
namespace fs = std::filesystem;

Status prepareOutputFolder(const fs::path& dir, bool force, bool resume) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) return Status::badInput("--out " + dir.string() + ": exists and is not a folder");
    const bool empty = fs::is_empty(dir, ec);
    const bool previousRun = fs::is_directory(dir / ".landmesh", ec);
    if (!empty && !previousRun && !force) {
      return Status::badInput("--out " + dir.string() +
                              ": folder is not empty and holds no previous landmesh run (use --force to write into it)");
    }
    if (previousRun && resume) {
      for (const char* name : {"scene.wrl", "report.json", "preview.png", "tileset.json"}) fs::remove(dir / name, ec);
      fs::remove_all(dir / ".landmesh" / "tmp", ec);
    } else if (previousRun) {
      for (const char* name : {"tiles", ".landmesh", "scene.wrl", "report.json", "preview.png", "tileset.json"}) fs::remove_all(dir / name, ec);
    }
  }
  fs::create_directories(dir / "tiles", ec);
  if (ec) return Status::runtime("--out " + dir.string() + ": cannot create folder: " + ec.message());
  fs::create_directories(dir / ".landmesh" / "preview", ec);
  fs::create_directories(dir / ".landmesh" / "tmp", ec);
  if (ec) return Status::runtime("--out " + dir.string() + ": cannot create folder: " + ec.message());
  return Status::ok();
}

}  // namespace landmesh
