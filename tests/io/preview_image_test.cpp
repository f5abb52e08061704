#include "landmesh/io/preview_image.hpp"

#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace landmesh {
namespace {

// encodePng writes a PNG that a real decoder (GDAL's PNG driver, libpng
// underneath) reads back to the same bytes, at a size that is no multiple
// of anything (filters work row by row on 3-byte pixels).
TEST(PreviewImage, PngDecodesToTheSameRgb) {
  const int w = 37, h = 23;
  std::vector<uint8_t> rgb(std::size_t(w) * h * 3);
  uint32_t s = 12345;
  for (uint8_t& b : rgb) b = uint8_t((s = s * 1664525u + 1013904223u) >> 24);
  std::string png;
  ASSERT_TRUE(encodePng(rgb, w, h, &png).isOk());
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  GDALAllRegister();
  const std::string path = "/vsimem/preview_image_test.png";
  VSILFILE* f = VSIFileFromMemBuffer(path.c_str(), reinterpret_cast<GByte*>(png.data()), png.size(), FALSE);
  ASSERT_NE(f, nullptr);
  VSIFCloseL(f);
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  EXPECT_EQ(ds->GetRasterXSize(), w);
  EXPECT_EQ(ds->GetRasterYSize(), h);
  ASSERT_EQ(ds->GetRasterCount(), 3);
  std::vector<uint8_t> back(rgb.size());
  int bands[3] = {1, 2, 3};
  EXPECT_EQ(ds->RasterIO(GF_Read, 0, 0, w, h, back.data(), w, h, GDT_Byte, 3, bands, 3, GSpacing(w) * 3, 1, nullptr),
            CE_None);
  GDALClose(ds);
  VSIUnlink(path.c_str());
  EXPECT_EQ(back, rgb);
}

// The run feeds preview.png a band of rows at a time as tile rows finish:
// any split of the rows gives the bytes of the whole image at once.
TEST(PreviewImage, PngRowsInBandsGiveTheSameBytes) {
  const int w = 41, h = 29;
  std::vector<uint8_t> rgb(std::size_t(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = uint8_t((i * 2654435761u) >> 13);
  std::string whole;
  ASSERT_TRUE(encodePng(rgb, w, h, &whole).isOk());
  for (int band : {1, 3, 7, 28}) {
    PngRowEncoder e;
    ASSERT_TRUE(e.begin(w, h).isOk());
    for (int y = 0; y < h; y += band)
      ASSERT_TRUE(e.addRows(rgb.data() + std::size_t(y) * w * 3, std::min(band, h - y)).isOk());
    std::string png;
    ASSERT_TRUE(e.finish(&png).isOk());
    EXPECT_TRUE(png == whole) << "bands of " << band;
  }
  // Too many rows, or too few at the end: refused.
  PngRowEncoder over;
  ASSERT_TRUE(over.begin(w, h).isOk());
  EXPECT_FALSE(over.addRows(rgb.data(), h + 1).isOk());
  PngRowEncoder under;
  ASSERT_TRUE(under.begin(w, h).isOk());
  ASSERT_TRUE(under.addRows(rgb.data(), h - 1).isOk());
  std::string png;
  EXPECT_FALSE(under.finish(&png).isOk());
}

TEST(PreviewImage, PngRefusesAnImageSmallerThanItsSize) {
  std::string png;
  const Status st = encodePng(std::vector<uint8_t>(10, 0), 4, 4, &png);
  EXPECT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("4 x 4"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace landmesh
