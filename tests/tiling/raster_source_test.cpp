// TileReader: heights as the DSM means them.
#include "landmesh/tiling/raster_source.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace landmesh {
namespace {

constexpr int kW = 37, kH = 23;

// Heights in metres, some of them nodata (NaN).
std::vector<double> sampleHeights() {
  std::vector<double> z(kW * kH);
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) z[j * kW + i] = 212.0 + 0.37 * i - 0.21 * j + ((i * 7 + j * 3) % 5) * 0.5;
  z[5 * kW + 6] = NAN;
  z[17 * kW + 30] = NAN;
  return z;
}

// The heights as GDAL would store them: Float32 as they are, or UInt16 with
// a band scale and offset (centimetres above 200 m) and nodata 65535.
std::string writeDsm(const std::string& path, bool scaled) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), kW, kH, 1, scaled ? GDT_UInt16 : GDT_Float32, nullptr);
  double gt[6] = {500000, 0.5, 0, 5400000, 0, -0.5};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  srs.importFromEPSG(25832);
  ds->SetSpatialRef(&srs);
  GDALRasterBand* b = ds->GetRasterBand(1);
  const std::vector<double> z = sampleHeights();
  std::vector<double> raw(z.size());
  if (scaled) {
    b->SetScale(0.01);
    b->SetOffset(200.0);
    b->SetNoDataValue(65535);
    for (std::size_t k = 0; k < z.size(); ++k) raw[k] = std::isnan(z[k]) ? 65535 : std::round((z[k] - 200.0) / 0.01);
  } else {
    raw = z;
  }
  EXPECT_EQ(b->RasterIO(GF_Write, 0, 0, kW, kH, raw.data(), kW, kH, GDT_Float64, 0, 0, nullptr), CE_None);
  GDALClose(ds);
  return path;
}

HeightGrid readAll(const std::string& path, int64_t sampling) {
  RasterInfo info;
  EXPECT_TRUE(inspectRaster(path, "--dsm", &info).isOk());
  std::unique_ptr<TileReader> reader;
  EXPECT_TRUE(TileReader::open(info, nullptr, makeRasterFrame(info, sampling), &reader).isOk());
  HeightGrid g;
  const PixelRect all{0, 0, (kW + sampling - 1) / sampling, (kH + sampling - 1) / sampling};
  EXPECT_TRUE(reader->readHeights(all, &g).isOk());
  return g;
}

TEST(TileReader, BandScaleAndOffsetGiveTheHeightsInMetres) {
  auto dir = test::tempDir("scaled_dsm");
  const std::string plain = writeDsm((dir / "float.tif").string(), false);
  const std::string scaled = writeDsm((dir / "uint16_cm.tif").string(), true);
  for (int64_t s : {1, 2}) {
    SCOPED_TRACE("sampling " + std::to_string(s));
    const HeightGrid a = readAll(plain, s), b = readAll(scaled, s);
    ASSERT_EQ(a.z.size(), b.z.size());
    for (std::size_t k = 0; k < a.z.size(); ++k) {
      ASSERT_EQ(std::isnan(a.z[k]), std::isnan(b.z[k])) << "pixel " << k;
      if (!std::isnan(a.z[k])) ASSERT_NEAR(a.z[k], b.z[k], 0.006) << "pixel " << k;
    }
  }
}

TEST(TileReader, ScaledDsmRunsAndChecksInMetres) {
  // End to end: the run meshes metres and `landmesh check` (its own reader)
  // measures the same heights, so the bound holds against them.
  auto dir = test::tempDir("scaled_dsm_run");
  const std::string scaled = writeDsm((dir / "uint16_cm.tif").string(), true);
  const std::string out = (dir / "out").string();
  auto r = test::runLandmesh("run --quiet --formats obj --tile-size 16 --overlap 2 --dsm " + scaled + " --out " + out);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto c = test::runLandmesh("check --out " + out + " --dsm " + scaled);
  ASSERT_EQ(c.exitCode, 0) << c.err;
  const auto report = nlohmann::json::parse(c.out);
  EXPECT_EQ(report["cracks"].get<int>(), 0);
  EXPECT_LE(report["max_error"].get<double>(), 0.5 + 1e-6);
  EXPECT_GT(report["max_error"].get<double>(), 0.0);
}

}  // namespace
}  // namespace landmesh
