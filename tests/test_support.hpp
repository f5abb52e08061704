// Helpers shared by the tests.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>

namespace landmesh::test {

// Path of a file under ../shared/data (the real lidar samples beside the
// repository). Empty when that folder is absent, as in a user's clone.
inline std::string sharedData(const std::string& relative) {
  std::filesystem::path p = std::filesystem::path(LANDMESH_SHARED_DATA) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

// A fresh empty temporary folder for one test.
inline std::filesystem::path tempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("landmesh_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace landmesh::test

// Skips the current test, saying why, when a file of ../shared/data is absent.
#define LANDMESH_REQUIRE_SHARED(var, relative)                                              \
  const std::string var = ::landmesh::test::sharedData(relative);                          \
  if (var.empty()) GTEST_SKIP() << "../shared/data/" << relative << " is absent (a user's clone has none)"
