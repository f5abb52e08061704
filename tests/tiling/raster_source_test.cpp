// TileReader: heights as the DSM means them.
#include "landmesh/tiling/raster_source.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <nlohmann/json.hpp>

#include <gdal_utils.h>

#include <cmath>
#include <random>
#include <string>
#include <thread>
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

// A tiled, compressed DSM and RGB orthophoto (blocks 16 x 16, edges not on
// block boundaries), as one GeoTIFF each or as a VRT mosaic of 2 x 2 tiles.
constexpr int kTW = 101, kTH = 77;

float tiledHeight(int i, int j) { return (i * 13 + j * 7) % 11 == 0 ? NAN : 100.0f + 0.25f * i - 0.5f * j + (i * j % 7); }
uint8_t tiledColor(int i, int j, int b) { return static_cast<uint8_t>((i * 3 + j * 5 + b * 70) % 256); }

void writeTiled(const std::string& path, bool rgb, int x0, int y0, int w, int h) {
  char** opts = nullptr;
  opts = CSLSetNameValue(opts, "TILED", "YES");
  opts = CSLSetNameValue(opts, "BLOCKXSIZE", "16");
  opts = CSLSetNameValue(opts, "BLOCKYSIZE", "16");
  opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
  if (!rgb) opts = CSLSetNameValue(opts, "PREDICTOR", "3");
  GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(path.c_str(), w, h, rgb ? 3 : 1,
                                                                             rgb ? GDT_Byte : GDT_Float32, opts);
  CSLDestroy(opts);
  double gt[6] = {600000 + x0 * 0.5, 0.5, 0, 5300000 - y0 * 0.5, 0, -0.5};
  ds->SetGeoTransform(gt);
  std::vector<float> z(static_cast<std::size_t>(w) * h);
  std::vector<uint8_t> c(static_cast<std::size_t>(w) * h * 3);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      z[j * w + i] = tiledHeight(x0 + i, y0 + j);
      for (int b = 0; b < 3; ++b) c[(j * w + i) * 3 + b] = tiledColor(x0 + i, y0 + j, b);
    }
  int bands[3] = {1, 2, 3};
  const CPLErr e = rgb ? ds->RasterIO(GF_Write, 0, 0, w, h, c.data(), w, h, GDT_Byte, 3, bands, 3, 3 * w, 1, nullptr)
                       : ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, w, h, z.data(), w, h, GDT_Float32, 0, 0, nullptr);
  EXPECT_EQ(e, CE_None);
  GDALClose(ds);
}

std::string writeMosaic(const std::filesystem::path& dir, bool rgb, bool vrt) {
  const std::string name = rgb ? "ortho" : "dsm";
  if (!vrt) {
    writeTiled((dir / (name + ".tif")).string(), rgb, 0, 0, kTW, kTH);
    return (dir / (name + ".tif")).string();
  }
  std::vector<std::string> tiles;
  for (int y = 0; y < kTH; y += 40)
    for (int x = 0; x < kTW; x += 50) {
      tiles.push_back((dir / (name + "_" + std::to_string(y) + "_" + std::to_string(x) + ".tif")).string());
      writeTiled(tiles.back(), rgb, x, y, std::min(50, kTW - x), std::min(40, kTH - y));
    }
  std::vector<const char*> names;
  for (const std::string& t : tiles) names.push_back(t.c_str());
  const std::string path = (dir / (name + ".vrt")).string();
  GDALDatasetH v = GDALBuildVRT(path.c_str(), static_cast<int>(names.size()), nullptr, names.data(), nullptr, nullptr);
  EXPECT_NE(v, nullptr);
  GDALClose(v);
  return path;
}

TEST(TileReader, ThreadsReadingThroughSharedBlocksGetTheFilesPixels) {
  // Readers open at once share the decoded blocks (evicted as they go: the
  // pattern's band is small here); every window must still hold exactly the
  // file's pixels, read by any reader, in any order, on a GeoTIFF and on a
  // VRT mosaic of tiled GeoTIFFs.
  GDALAllRegister();
  for (bool vrt : {false, true}) {
    SCOPED_TRACE(vrt ? "vrt" : "geotiff");
    auto dir = test::tempDir(vrt ? "shared_blocks_vrt" : "shared_blocks_tif");
    RasterInfo dsm, ortho;
    ASSERT_TRUE(inspectRaster(writeMosaic(dir, false, vrt), "--dsm", &dsm).isOk());
    ASSERT_TRUE(inspectRaster(writeMosaic(dir, true, vrt), "--ortho", &ortho).isOk());
    const RasterFrame frame = makeRasterFrame(dsm, 1);
    const ReadPattern pattern{20, false};
    EXPECT_GT(readCacheBytes(dsm, &ortho, pattern), 0);
    std::vector<std::unique_ptr<TileReader>> readers(2);
    for (auto& r : readers) ASSERT_TRUE(TileReader::open(dsm, &ortho, frame, &r, pattern).isOk());
    std::vector<int> mismatches(readers.size(), 0), failures(readers.size(), 0);
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < readers.size(); ++t)
      threads.emplace_back([&, t] {
        std::mt19937 rng(static_cast<unsigned>(17 + t));
        for (int n = 0; n < 60; ++n) {
          const int x0 = static_cast<int>(rng() % kTW), y0 = static_cast<int>(rng() % kTH);
          const int x1 = std::min(kTW, x0 + 1 + static_cast<int>(rng() % 40));
          const int y1 = std::min(kTH, y0 + 1 + static_cast<int>(rng() % 40));
          HeightGrid g;
          if (!readers[t]->readHeights({x0, y0, x1, y1}, &g).isOk() || !readers[t]->readColors({x0, y0, x1, y1}, &g).isOk()) {
            ++failures[t];
            continue;
          }
          for (int j = y0; j < y1; ++j)
            for (int i = x0; i < x1; ++i) {
              const std::size_t k = g.index(i - x0, j - y0);
              const float want = tiledHeight(i, j);
              mismatches[t] += std::isnan(want) ? !std::isnan(g.z[k]) : g.z[k] != want;
              mismatches[t] += g.colors[k].r != tiledColor(i, j, 0) / 255.0f || g.colors[k].b != tiledColor(i, j, 2) / 255.0f;
            }
        }
      });
    for (auto& th : threads) th.join();
    for (std::size_t t = 0; t < readers.size(); ++t) {
      EXPECT_EQ(failures[t], 0) << "reader " << t;
      EXPECT_EQ(mismatches[t], 0) << "reader " << t;
    }
  }
}

}  // namespace
}  // namespace landmesh
