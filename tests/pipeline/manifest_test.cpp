#include "landmesh/pipeline/manifest.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "landmesh/io/atomic_file.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {

namespace fs = std::filesystem;

TilePlan smallPlan() {
  TilePlan p;
  EXPECT_TRUE(makeTilePlan(400, 300, {100, 4, 1}, &p).isOk());
  return p;
}

TileResult tile(TileKey k, const fs::path& tilesDir) {
  TileResult r;
  r.key = k;
  r.trianglesIn = 100;
  r.trianglesOut = 7;
  r.zmin = 1.5;
  r.zmax = 2.25;
  const std::string bytes = "tile " + k.name();
  EXPECT_TRUE(writeFileAtomic(tilesDir / (k.name() + ".obj"), tilesDir, bytes).isOk());
  r.files = {{k.name() + ".obj", checksum64(bytes)}};
  return r;
}

TEST(Manifest, LivesWhereItIsToldAndResumesOnlyIntactTiles) {
  const fs::path dir = test::tempDir("manifest_location");
  const ManifestLocation where{dir / "book", dir / "tiles", dir / "book" / "tmp", "a shard"};
  fs::create_directories(where.tmpDir);
  fs::create_directories(where.tilesDir);
  const TilePlan plan = smallPlan();
  const nlohmann::json fingerprint = {{"version", "1"}, {"tiling", 100}};
  {
    Manifest m;
    ASSERT_TRUE(m.create(where, fingerprint).isOk());
    ASSERT_TRUE(m.append(tile({0, 0}, where.tilesDir)).isOk());
    ASSERT_TRUE(m.append(tile({1, 2}, where.tilesDir)).isOk());
    ASSERT_TRUE(m.append(tile({2, 3}, where.tilesDir)).isOk());
  }
  EXPECT_TRUE(fs::exists(dir / "book" / "run.json"));
  { std::ofstream cut(dir / "book" / "manifest.jsonl", std::ios::app); cut << "{\"row\": 0, \"co"; }  // a crash mid-line
  std::map<int64_t, TileResult> records;
  ASSERT_TRUE(Manifest::readRecords(where, plan, &records).isOk());
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records.at(plan.indexOf({1, 2})).zmax, 2.25);
  // A tile whose file changed is not finished any more.
  { std::ofstream f(where.tilesDir / "1_2.obj"); f << "altered"; }
  std::map<int64_t, TileResult> finished;
  Manifest again;
  ASSERT_TRUE(again.resume(where, fingerprint, plan, &finished).isOk());
  EXPECT_EQ(finished.size(), 2u);
  EXPECT_FALSE(finished.count(plan.indexOf({1, 2})));
  const Status other = Manifest().resume(where, {{"version", "1"}, {"tiling", 50}}, plan, &finished);
  EXPECT_EQ(other.kind(), StatusKind::kBadInput);
  EXPECT_EQ(other.message(), "--resume: a shard was made with other tiling (run without --resume to start again)");
  EXPECT_FALSE(Manifest::readRecords({dir / "nothing", dir, dir, "x"}, plan, &records).isOk());
}

}  // namespace
}  // namespace landmesh
