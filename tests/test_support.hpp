// Helpers shared by the tests.
#pragma once

#include <gdal.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace landmesh::test {

// Path of a file under ../shared/data (the real lidar samples beside the
// repository). Empty when that folder is absent, as in a user's clone.
inline std::string sharedData(const std::string& relative) {
  std::filesystem::path p = std::filesystem::path(LANDMESH_SHARED_DATA) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

// The folders tempDir made, removed when the test process ends, so that a
// suite run leaves nothing in the temporary folder (runs and CI machines
// share a disk). LANDMESH_KEEP_TEST_DIRS=1 keeps them for a look after a
// failure. Only the process that made them removes them: a forked child
// that exits normally must not delete its parent's folders.
class TempDirs {
 public:
  void add(const std::filesystem::path& p) {
    if (std::find(paths_.begin(), paths_.end(), p) == paths_.end()) paths_.push_back(p);
  }
  ~TempDirs() {
    const char* keep = std::getenv("LANDMESH_KEEP_TEST_DIRS");
    if (::getpid() != owner_ || (keep && std::string(keep) == "1")) return;
    std::error_code ignored;
    for (const auto& p : paths_) std::filesystem::remove_all(p, ignored);
  }

 private:
  pid_t owner_ = ::getpid();
  std::vector<std::filesystem::path> paths_;
};

inline TempDirs& tempDirs() {
  static TempDirs dirs;
  return dirs;
}

// A fresh empty temporary folder for one test, removed when the process ends.
inline std::filesystem::path tempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("landmesh_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  tempDirs().add(p);
  return p;
}

}  // namespace landmesh::test

// Skips the current test, saying why, when a file of ../shared/data is absent.
#define LANDMESH_REQUIRE_SHARED(var, relative)                                              \
  const std::string var = ::landmesh::test::sharedData(relative);                          \
  if (var.empty()) GTEST_SKIP() << "../shared/data/" << relative << " is absent (a user's clone has none)"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <vector>

namespace landmesh::test {

struct CommandResult {
  int exitCode = -1;
  std::string out, err;
};

inline std::string readText(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs the landmesh binary with `args` (already shell-quoted where needed).
inline CommandResult runLandmesh(const std::string& args) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto outPath = dir / ("lm_out_" + tag), errPath = dir / ("lm_err_" + tag);
  const std::string cmd = std::string(LANDMESH_BINARY) + " " + args + " >" + outPath.string() + " 2>" + errPath.string();
  const int raw = std::system(cmd.c_str());
  CommandResult r;
  r.exitCode = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = readText(outPath);
  r.err = readText(errPath);
  std::filesystem::remove(outPath);
  std::filesystem::remove(errPath);
  return r;
}

// Starts the landmesh binary with `args` (split on spaces) without waiting
// for it, its stderr to `errPath` (/dev/null when empty); its pid.
inline pid_t spawnLandmesh(const std::string& args, const std::string& errPath = "") {
  std::vector<std::string> parts{LANDMESH_BINARY};
  std::stringstream in(args);
  for (std::string a; in >> a;) parts.push_back(a);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& p : parts) argv.push_back(p.data());
    argv.push_back(nullptr);
    if (!freopen(errPath.empty() ? "/dev/null" : errPath.c_str(), "w", stderr)) _exit(126);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Every regular file under `dir` (relative path -> bytes), skipping names in `skip`.
inline std::vector<std::pair<std::string, std::string>> folderFiles(const std::filesystem::path& dir,
                                                                      const std::vector<std::string>& skip) {
  std::vector<std::pair<std::string, std::string>> files;
  for (auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = std::filesystem::relative(e.path(), dir).string();
    bool skipped = false;
    for (const auto& s : skip) skipped |= rel.rfind(s, 0) == 0;
    if (!skipped) files.emplace_back(rel, readText(e.path()));
  }
  std::sort(files.begin(), files.end());
  return files;
}

// gdal_translate src dst with `args` (e.g. {"-co", "TILED=NO"}); false
// when GDAL fails.
inline bool translateRaster(const std::string& src, const std::string& dst, std::vector<std::string> args) {
  GDALAllRegister();
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  GDALTranslateOptions* o = GDALTranslateOptionsNew(argv.data(), nullptr);
  GDALDatasetH in = GDALOpen(src.c_str(), GA_ReadOnly);
  GDALDatasetH out = in ? GDALTranslate(dst.c_str(), in, o, nullptr) : nullptr;
  const bool ok = out != nullptr;
  if (out) GDALClose(out);
  if (in) GDALClose(in);
  GDALTranslateOptionsFree(o);
  return ok;
}

}  // namespace landmesh::test
