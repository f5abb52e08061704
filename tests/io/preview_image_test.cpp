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

// Decodes a PNG with GDAL's PNG driver (libpng underneath) into RGB.
std::vector<uint8_t> decodeWithGdal(std::string png, int* w, int* h) {
  GDALAllRegister();
  const std::string path = "/vsimem/preview_bands_test.png";
  VSILFILE* f = VSIFileFromMemBuffer(path.c_str(), reinterpret_cast<GByte*>(png.data()), png.size(), FALSE);
  if (!f) return {};
  VSIFCloseL(f);
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  std::vector<uint8_t> rgb;
  if (ds && ds->GetRasterCount() == 3) {
    *w = ds->GetRasterXSize(), *h = ds->GetRasterYSize();
    rgb.resize(std::size_t(*w) * *h * 3);
    int bands[3] = {1, 2, 3};
    if (ds->RasterIO(GF_Read, 0, 0, *w, *h, rgb.data(), *w, *h, GDT_Byte, 3, bands, 3, GSpacing(*w) * 3, 1, nullptr) !=
        CE_None)
      rgb.clear();
  }
  if (ds) GDALClose(ds);
  VSIUnlink(path.c_str());
  return rgb;
}

// preview.png in bands deflated on their own: a real decoder reads the
// assembly back to the same pixels for any split, and a band's bytes depend
// on its rows only (what lets --update keep it), kept through pack/unpack.
TEST(PreviewImage, PngBandsDecodeToTheSameRgbAndDependOnTheirRowsOnly) {
  const int w = 43, h = 31;
  std::vector<uint8_t> rgb(std::size_t(w) * h * 3);
  uint32_t s = 777;
  for (uint8_t& b : rgb) b = uint8_t((s = s * 1664525u + 1013904223u) >> 24);
  auto assemble = [&](const std::vector<int>& cuts, std::vector<PngBand>* bands) {
    std::string png = pngHead(w, h);
    uint32_t adler = 1;
    int y = 0;
    for (int rows : cuts) {
      PngBand band;
      EXPECT_TRUE(encodePngBand(rgb.data() + std::size_t(y) * w * 3, w, rows, &band).isOk());
      EXPECT_EQ(band.rows, rows);
      adler = combinePngAdler(adler, band);
      png += band.idat;
      if (bands) bands->push_back(band);
      y += rows;
    }
    EXPECT_EQ(y, h);
    return png + pngTail(adler);
  };
  for (const std::vector<int>& cuts : {std::vector<int>{31}, {1, 30}, {10, 10, 11}, {5, 1, 25}}) {
    int dw = 0, dh = 0;
    EXPECT_EQ(decodeWithGdal(assemble(cuts, nullptr), &dw, &dh), rgb) << cuts.size() << " bands";
    EXPECT_EQ(dw, w);
    EXPECT_EQ(dh, h);
  }
  std::vector<PngBand> before;
  const std::string png = assemble({10, 10, 11}, &before);
  // Other rows in the first band: the others' bytes are the same.
  for (std::size_t k = 0; k < std::size_t(w) * 3 * 10; ++k) rgb[k] ^= 0x5a;
  std::vector<PngBand> after;
  const std::string changed = assemble({10, 10, 11}, &after);
  EXPECT_NE(after[0].idat, before[0].idat);
  EXPECT_EQ(after[1].idat, before[1].idat);
  EXPECT_EQ(after[2].idat, before[2].idat);
  EXPECT_NE(changed, png);
  PngBand back;
  ASSERT_TRUE(unpackPngBand(packPngBand(after[1]), &back));
  EXPECT_EQ(back.idat, after[1].idat);
  EXPECT_EQ(back.adler, after[1].adler);
  EXPECT_EQ(back.rawBytes, after[1].rawBytes);
  EXPECT_EQ(back.rows, 10);
  std::string damaged = packPngBand(after[1]);
  damaged.back() ^= 1;
  EXPECT_FALSE(unpackPngBand(damaged, &back));
}

TEST(PreviewImage, PngRefusesAnImageSmallerThanItsSize) {
  std::string png;
  const Status st = encodePng(std::vector<uint8_t>(10, 0), 4, 4, &png);
  EXPECT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("4 x 4"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace landmesh
