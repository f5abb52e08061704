// hashStoredBlocks: a changed pixel changes exactly its block's hash, a
// change of what decodes the blocks (nodata) changes the layout, and files
// it cannot read block by block (JPEG, a VRT, overviews) are not usable.
#include "landmesh/tiling/stored_blocks.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_support.hpp"

namespace landmesh {
namespace {

constexpr int kW = 200, kH = 130;

// A Float32 GeoTIFF tiled 64 x 64 (DEFLATE unless `options` say otherwise).
std::string writeTiled(const std::string& path, std::vector<std::string> options = {"COMPRESS=DEFLATE"}) {
  GDALAllRegister();
  options.push_back("TILED=YES");
  options.push_back("BLOCKXSIZE=64");
  options.push_back("BLOCKYSIZE=64");
  std::vector<char*> co;
  for (auto& o : options) co.push_back(o.data());
  co.push_back(nullptr);
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), kW, kH, 1, GDT_Float32, co.data());
  EXPECT_NE(ds, nullptr);
  std::vector<float> z(kW * kH);
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) z[j * kW + i] = 100.0f + 0.25f * i + 0.5f * j;
  EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, kW, kH, z.data(), kW, kH, GDT_Float32, 0, 0, nullptr),
            CE_None);
  GDALClose(ds);
  return path;
}

void setPixel(const std::string& path, int x, int y, float v) {
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE);
  ASSERT_NE(ds, nullptr);
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, x, y, 1, 1, &v, 1, 1, GDT_Float32, 0, 0, nullptr), CE_None);
  GDALClose(ds);
}

StoredBlocks hashed(const std::string& path) {
  StoredBlocks b;
  const Status s = hashStoredBlocks(path, "--dsm", 1, &b);
  EXPECT_TRUE(s.isOk()) << s.message();
  return b;
}

TEST(StoredBlocks, AChangedPixelChangesItsBlockOnly) {
  const auto dir = test::tempDir("stored_blocks");
  for (const char* compress : {"COMPRESS=DEFLATE", "COMPRESS=NONE"}) {
    const std::string path = writeTiled((dir / (std::string(compress).substr(9) + ".tif")).string(), {compress});
    const StoredBlocks before = hashed(path);
    ASSERT_TRUE(before.usable()) << compress;
    EXPECT_EQ(before.across(), 4);
    EXPECT_EQ(before.down(), 3);
    EXPECT_TRUE(changedBlockRects(before, hashed(path)).empty()) << compress;
    setPixel(path, 130, 70, -5.0f);  // block column 2, row 1
    const StoredBlocks after = hashed(path);
    ASSERT_TRUE(after.usable());
    EXPECT_EQ(after.layout, before.layout);
    const std::vector<PixelRect> changed = changedBlockRects(before, after);
    ASSERT_EQ(changed.size(), 1u) << compress;
    EXPECT_EQ(changed[0], (PixelRect{128, 64, 192, 128}));
    EXPECT_TRUE(touchesAny({120, 60, 129, 65}, changed));
    EXPECT_FALSE(touchesAny({0, 0, 128, 64}, changed));
    // The last, partial block is clipped to the raster.
    setPixel(path, 199, 129, -5.0f);
    const std::vector<PixelRect> two = changedBlockRects(before, hashed(path));
    ASSERT_EQ(two.size(), 2u);
    EXPECT_EQ(two[1], (PixelRect{192, 128, 200, 130}));
  }
}

TEST(StoredBlocks, NodataIsPartOfTheLayout) {
  const auto dir = test::tempDir("stored_blocks_nodata");
  const std::string path = writeTiled((dir / "dsm.tif").string());
  const StoredBlocks before = hashed(path);
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE);
  ASSERT_NE(ds, nullptr);
  ds->GetRasterBand(1)->SetNoDataValue(100.0);
  GDALClose(ds);
  const StoredBlocks after = hashed(path);
  ASSERT_TRUE(after.usable());
  EXPECT_NE(after.layout, before.layout);
}

TEST(StoredBlocks, FilesItCannotReadBlockByBlockAreNotUsable) {
  const auto dir = test::tempDir("stored_blocks_unusable");
  const std::string tif = writeTiled((dir / "dsm.tif").string());
  // A VRT over it.
  const std::string vrt = (dir / "dsm.vrt").string();
  ASSERT_TRUE(test::translateRaster(tif, vrt, {"-of", "VRT"}));
  EXPECT_FALSE(hashed(vrt).usable());
  // Internal overviews.
  const std::string ovr = writeTiled((dir / "ovr.tif").string());
  {
    GDALDataset* ds = GDALDataset::Open(ovr.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE);
    ASSERT_NE(ds, nullptr);
    int levels[] = {2};
    ASSERT_EQ(ds->BuildOverviews("AVERAGE", 1, levels, 0, nullptr, nullptr, nullptr), CE_None);
    GDALClose(ds);
  }
  EXPECT_FALSE(hashed(ovr).usable());
  // JPEG (its tables are outside the blocks).
  const std::string jpeg = (dir / "jpeg.tif").string();
  ASSERT_TRUE(test::translateRaster(tif, jpeg, {"-ot", "Byte", "-scale", "-co", "COMPRESS=JPEG", "-co", "TILED=YES"}));
  EXPECT_FALSE(hashed(jpeg).usable());
  // A missing file is an error naming it.
  StoredBlocks none;
  const Status s = hashStoredBlocks((dir / "absent.tif").string(), "--dsm", 1, &none);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("absent.tif"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace landmesh
