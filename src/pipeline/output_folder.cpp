#include "output_folder.hpp"

#include <vector>

#include "landmesh/pipeline/shard_folder.hpp"

namespace landmesh {
namespace fs = std::filesystem;

Status checkOutputFolder(const fs::path& dir, bool force, bool* previousRun) {
  std::error_code ec;
  *previousRun = false;
  if (!fs::exists(dir, ec)) return Status::ok();
  if (!fs::is_directory(dir, ec)) return Status::badInput("--out " + dir.string() + ": exists and is not a folder");
  *previousRun = fs::is_directory(dir / ".landmesh", ec);
  if (!fs::is_empty(dir, ec) && !*previousRun && !force)
    return Status::badInput("--out " + dir.string() +
                            ": folder is not empty and holds no previous landmesh run (use --force to write into it)");
  return Status::ok();
}

Status lockOutputFolder(const fs::path& dir, RunLock::Mode mode, const std::string& what, RunLock* lock) {
  std::error_code ec;
  fs::create_directories(dir / ".landmesh", ec);
  if (ec) return Status::runtime("--out " + dir.string() + ": cannot create folder: " + ec.message());
  LANDMESH_RETURN_IF_ERROR(lock->tryLock(folderLockPath(dir), mode));
  if (lock->held()) return Status::ok();
  if (lock->otherOwner().pid > 0)  // an exclusive holder: a one-machine run or finish
    return Status::badInput(what + ": another landmesh process (" + lock->otherOwner().text() + ") is writing into " +
                            dir.string() + "; wait for it to end");
  const std::string shard = describeRunningShard(dir);
  return Status::badInput(what + ": the shards of a sharded run are writing into " + dir.string() +
                          (shard.empty() ? std::string() : " (" + shard + ")") + "; wait for them to end");
}

Status prepareOutputFolder(const fs::path& dir, bool force, bool resume, RunLock* lock) {
  bool previousRun = false;
  LANDMESH_RETURN_IF_ERROR(checkOutputFolder(dir, force, &previousRun));
  if (previousRun && resume && fs::exists(shardedRunPath(dir)))
    return Status::badInput("--resume: --out " + dir.string() +
                            " holds a sharded run (resume its shards with --shard K/N --resume, then landmesh "
                            "finish; or run without --resume to start again)");
  LANDMESH_RETURN_IF_ERROR(lockOutputFolder(dir, RunLock::Mode::kExclusive, "--out " + dir.string(), lock));
  std::error_code ec;
  if (previousRun && resume) {
    for (const char* name : {"scene.wrl", "report.json", "preview.png", "tileset.json"}) fs::remove(dir / name, ec);
    fs::remove_all(dir / ".landmesh" / "tmp", ec);
  } else if (previousRun) {
    for (const char* name : {"tiles", "scene.wrl", "report.json", "preview.png", "tileset.json", "index.html"})
      fs::remove_all(dir / name, ec);
    // Everything of the bookkeeping but the lock this run holds.
    std::vector<fs::path> old;
    for (const auto& e : fs::directory_iterator(dir / ".landmesh", ec))
      if (e.path().filename() != "lock") old.push_back(e.path());
    for (const fs::path& p : old) fs::remove_all(p, ec);
  }
  fs::create_directories(dir / "tiles", ec);
  if (ec) return Status::runtime("--out " + dir.string() + ": cannot create folder: " + ec.message());
  fs::create_directories(dir / ".landmesh" / "preview", ec);
  fs::create_directories(dir / ".landmesh" / "seams", ec);
  fs::create_directories(dir / ".landmesh" / "tmp", ec);
  if (ec) return Status::runtime("--out " + dir.string() + ": cannot create folder: " + ec.message());
  return Status::ok();
}

}  // namespace landmesh
