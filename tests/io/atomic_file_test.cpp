#include "landmesh/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

// Pieces appended, then committed: the file holds them all, and nothing is
// left in the temporary folder; before the commit the final name is absent.
TEST(AtomicFileWriter, PiecesAppearOnlyWhenCommitted) {
  const fs::path dir = test::tempDir("atomic_pieces");
  fs::create_directories(dir / "tmp");
  {
    AtomicFileWriter w(dir / "out.bin", dir / "tmp");
    ASSERT_TRUE(w.append("abc").isOk());
    ASSERT_TRUE(w.append("").isOk());
    ASSERT_TRUE(w.append("defg").isOk());
    EXPECT_FALSE(fs::exists(dir / "out.bin"));
    ASSERT_TRUE(w.commit().isOk());
  }
  std::string bytes;
  ASSERT_TRUE(readFile(dir / "out.bin", &bytes).isOk());
  EXPECT_EQ(bytes, "abcdefg");
  EXPECT_TRUE(fs::is_empty(dir / "tmp"));
}

// Destroyed without a commit: no file under either name.
TEST(AtomicFileWriter, UncommittedLeavesNothing) {
  const fs::path dir = test::tempDir("atomic_abandoned");
  fs::create_directories(dir / "tmp");
  {
    AtomicFileWriter w(dir / "out.bin", dir / "tmp");
    ASSERT_TRUE(w.append("partial").isOk());
  }
  EXPECT_FALSE(fs::exists(dir / "out.bin"));
  EXPECT_TRUE(fs::is_empty(dir / "tmp"));
}

// A temporary folder that does not exist: every call fails, naming the file.
TEST(AtomicFileWriter, FailureNamesTheFileAndSticks) {
  const fs::path dir = test::tempDir("atomic_missing");
  AtomicFileWriter w(dir / "out.bin", dir / "no_such_tmp");
  const Status a = w.append("x");
  EXPECT_FALSE(a.isOk());
  EXPECT_NE(a.message().find((dir / "out.bin").string()), std::string::npos) << a.message();
  EXPECT_NE(a.message().find("open"), std::string::npos) << a.message();
  EXPECT_FALSE(w.commit().isOk());
  EXPECT_FALSE(fs::exists(dir / "out.bin"));
}

}  // namespace
}  // namespace landmesh
