#include "landmesh/synth/town_generator.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <vector>

#include "test_support.hpp"

namespace landmesh {
namespace {

std::vector<float> heights(const TownOptions& o, int64_t x0, int64_t y0, int64_t w, int64_t h) {
  std::vector<float> z(static_cast<size_t>(w * h));
  renderTownHeights(o, x0, y0, w, h, z.data());
  return z;
}

std::vector<uint8_t> colors(const TownOptions& o, int64_t x0, int64_t y0, int64_t w, int64_t h) {
  std::vector<uint8_t> rgb(static_cast<size_t>(w * h * 3));
  renderTownColors(o, x0, y0, w, h, rgb.data());
  return rgb;
}

std::vector<uint8_t> covers(const TownOptions& o, int64_t x0, int64_t y0, int64_t w, int64_t h) {
  std::vector<uint8_t> c(static_cast<size_t>(w * h));
  renderTownCover(o, x0, y0, w, h, c.data());
  return c;
}

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// The sub-window [x, x+w) x [y, y+h) of a row-major raster `width` wide with
// `channels` values per pixel.
template <class T>
std::vector<T> crop(const std::vector<T>& all, int64_t width, int channels, int64_t x, int64_t y, int64_t w,
                    int64_t h) {
  std::vector<T> out;
  for (int64_t j = y; j < y + h; ++j) {
    const auto row = all.begin() + (j * width + x) * channels;
    out.insert(out.end(), row, row + w * channels);
  }
  return out;
}

double fractionOf(const std::vector<uint8_t>& cover, TownCover c) {
  return static_cast<double>(std::count(cover.begin(), cover.end(), static_cast<uint8_t>(c))) /
         static_cast<double>(cover.size());
}

double fractionNodata(const std::vector<float>& z) {
  return static_cast<double>(std::count(z.begin(), z.end(), kTownNodata)) / static_cast<double>(z.size());
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// A 2048 x 2048 scene (410 m square at 0.2 m): a few dozen blocks.
struct BigScene {
  static constexpr int64_t kSide = 2048;
  TownOptions options;
  std::vector<float> z;
  std::vector<uint8_t> cover;
  BigScene() : z(heights(options, 0, 0, kSide, kSide)), cover(covers(options, 0, 0, kSide, kSide)) {}
  float at(int64_t x, int64_t y) const { return z[static_cast<size_t>(y * kSide + x)]; }
  uint8_t coverAt(int64_t x, int64_t y) const { return cover[static_cast<size_t>(y * kSide + x)]; }
  // True when the 5 x 5 pixels around (x, y) all have cover c.
  bool interiorOf(int64_t x, int64_t y, TownCover c) const {
    for (int64_t j = y - 2; j <= y + 2; ++j) {
      for (int64_t i = x - 2; i <= x + 2; ++i) {
        if (coverAt(i, j) != static_cast<uint8_t>(c)) return false;
      }
    }
    return true;
  }
  // Height gradient magnitude from central differences over 2 pixels.
  double slopeAt(int64_t x, int64_t y) const {
    const double twoPixels = 2.0 * options.pixelSize;
    const double gx = (at(x + 1, y) - at(x - 1, y)) / twoPixels, gy = (at(x, y + 1) - at(x, y - 1)) / twoPixels;
    return std::hypot(gx, gy);
  }
};

const BigScene& bigScene() {
  static const BigScene scene;
  return scene;
}

TEST(TownGenerator, SameWindowTwiceGivesSameBytes) {
  TownOptions o;
  o.holeFraction = 0.05;
  EXPECT_TRUE(sameBytes(heights(o, 1001, 2003, 300, 200), heights(o, 1001, 2003, 300, 200)));
  EXPECT_TRUE(sameBytes(colors(o, 1001, 2003, 300, 200), colors(o, 1001, 2003, 300, 200)));
  EXPECT_TRUE(sameBytes(covers(o, 1001, 2003, 300, 200), covers(o, 1001, 2003, 300, 200)));
}

TEST(TownGenerator, WindowAloneEqualsSameWindowOfBiggerRender) {
  TownOptions o;
  o.holeFraction = 0.03;
  const int64_t W = 900, H = 700;  // big enough to be rendered in parallel
  const std::vector<float> allZ = heights(o, 0, 0, W, H);
  const std::vector<uint8_t> allRgb = colors(o, 0, 0, W, H);
  const std::vector<uint8_t> allCover = covers(o, 0, 0, W, H);
  struct Window {
    int64_t x, y, w, h;
  };
  for (const Window& win : {Window{37, 91, 123, 77}, Window{333, 251, 301, 199}, Window{899, 699, 1, 1},
                            Window{1, 3, 897, 5}, Window{501, 17, 3, 681}}) {
    SCOPED_TRACE(::testing::Message() << "window " << win.x << "," << win.y << " " << win.w << "x" << win.h);
    EXPECT_TRUE(sameBytes(heights(o, win.x, win.y, win.w, win.h), crop(allZ, W, 1, win.x, win.y, win.w, win.h)));
    EXPECT_TRUE(sameBytes(colors(o, win.x, win.y, win.w, win.h), crop(allRgb, W, 3, win.x, win.y, win.w, win.h)));
    EXPECT_TRUE(sameBytes(covers(o, win.x, win.y, win.w, win.h), crop(allCover, W, 1, win.x, win.y, win.w, win.h)));
  }
}

TEST(TownGenerator, SeedChangesTheScene) {
  TownOptions a, b;
  b.seed = 2;
  const std::vector<uint8_t> ca = covers(a, 0, 0, 512, 512), cb = covers(b, 0, 0, 512, 512);
  size_t differing = 0;
  for (size_t k = 0; k < ca.size(); ++k) differing += ca[k] != cb[k];
  EXPECT_GT(differing, ca.size() / 5);
}

TEST(TownGenerator, PixelSizeScalesTheSameTown) {
  // The scene is laid out in metres: pixel (x, y) at 1 m has its centre
  // where pixel (5x + 2, 5y + 2) at 0.2 m has (up to rounding of 0.2).
  TownOptions coarse, fine;
  coarse.pixelSize = 1.0;
  const std::vector<uint8_t> c = covers(coarse, 0, 0, 300, 300), f = covers(fine, 0, 0, 1500, 1500);
  size_t agree = 0;
  for (int64_t y = 0; y < 300; ++y) {
    for (int64_t x = 0; x < 300; ++x) agree += c[y * 300 + x] == f[(5 * y + 2) * 1500 + 5 * x + 2];
  }
  EXPECT_GT(agree, 300u * 300u * 995 / 1000);
}

TEST(TownGenerator, HeightsAndCoverArePlausible) {
  const BigScene& s = bigScene();
  const auto [lo, hi] = std::minmax_element(s.z.begin(), s.z.end());
  EXPECT_GT(*lo, 440.0f);  // terrain 480 m +- 20 m, no holes asked
  EXPECT_LT(*hi, 540.0f);
  EXPECT_GT(*hi - *lo, 15.0f);  // rolling terrain plus buildings

  EXPECT_GT(fractionOf(s.cover, TownCover::kStreet), 0.08);
  EXPECT_LT(fractionOf(s.cover, TownCover::kStreet), 0.35);
  EXPECT_GT(fractionOf(s.cover, TownCover::kPavement), 0.03);
  EXPECT_GT(fractionOf(s.cover, TownCover::kGround), 0.2);
  EXPECT_GT(fractionOf(s.cover, TownCover::kTree), 0.02);

  // Buildings stand 3-21 m above the street beside them; trees 5-15 m (+
  // roughness) above theirs: compare each class with the street pixels of
  // the same 256 x 256 tile (terrain changes little within 51 m).
  for (int64_t ty = 0; ty < BigScene::kSide; ty += 256) {
    for (int64_t tx = 0; tx < BigScene::kSide; tx += 256) {
      double street = 0, n = 0, maxRoof = -1e9, maxTree = -1e9;
      for (int64_t y = ty; y < ty + 256; ++y) {
        for (int64_t x = tx; x < tx + 256; ++x) {
          const auto c = static_cast<TownCover>(s.coverAt(x, y));
          if (c == TownCover::kStreet) street += s.at(x, y), ++n;
          if (c == TownCover::kFlatRoof || c == TownCover::kGableRoof || c == TownCover::kHipRoof) {
            maxRoof = std::max(maxRoof, double(s.at(x, y)));
          }
          if (c == TownCover::kTree) maxTree = std::max(maxTree, double(s.at(x, y)));
        }
      }
      if (n < 100) continue;
      street /= n;
      if (maxRoof > -1e9) EXPECT_LT(maxRoof - street, 21.0 + 2.5) << "tile " << tx << "," << ty;
      if (maxTree > -1e9) EXPECT_LT(maxTree - street, 15.5 + 2.5) << "tile " << tx << "," << ty;
    }
  }
}

TEST(TownGenerator, SensorNoiseIsAFewCentimetres) {
  // Neighbouring street pixels differ by noise alone (the street is level
  // across 0.2 m to a millimetre): sd(difference) = sqrt(2) * sd(noise).
  const BigScene& s = bigScene();
  double sum = 0, sum2 = 0, n = 0;
  for (int64_t y = 2; y < BigScene::kSide - 2; ++y) {
    for (int64_t x = 2; x < BigScene::kSide - 3; ++x) {
      if (!s.interiorOf(x, y, TownCover::kStreet) || !s.interiorOf(x + 1, y, TownCover::kStreet)) continue;
      const double d = double(s.at(x + 1, y)) - double(s.at(x, y));
      sum += d, sum2 += d * d, ++n;
    }
  }
  ASSERT_GT(n, 10000);
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n)) / std::sqrt(2.0);
  EXPECT_GT(sd, 0.015);
  EXPECT_LT(sd, 0.035);
}

TEST(TownGenerator, AllRoofTypesOccurWithTheirSlopes) {
  const BigScene& s = bigScene();
  EXPECT_GT(fractionOf(s.cover, TownCover::kFlatRoof), 0.02);
  EXPECT_GT(fractionOf(s.cover, TownCover::kGableRoof), 0.01);
  EXPECT_GT(fractionOf(s.cover, TownCover::kHipRoof), 0.01);

  // Pitched roof planes slope 25-45 degrees (tan 0.47-1.0; the steepest
  // are flattened to stay under 20 m); flat roofs only carry noise.
  std::vector<double> gable, hip, flat;
  for (int64_t y = 2; y < BigScene::kSide - 2; y += 2) {
    for (int64_t x = 2; x < BigScene::kSide - 2; x += 2) {
      if (s.interiorOf(x, y, TownCover::kGableRoof)) gable.push_back(s.slopeAt(x, y));
      if (s.interiorOf(x, y, TownCover::kHipRoof)) hip.push_back(s.slopeAt(x, y));
      if (s.interiorOf(x, y, TownCover::kFlatRoof)) flat.push_back(s.slopeAt(x, y));
    }
  }
  ASSERT_GT(gable.size(), 1000u);
  ASSERT_GT(hip.size(), 1000u);
  ASSERT_GT(flat.size(), 1000u);
  EXPECT_GT(median(gable), 0.45);
  EXPECT_LT(median(gable), 1.0);
  EXPECT_GT(median(hip), 0.45);
  EXPECT_LT(median(hip), 1.0);
  EXPECT_LT(median(flat), 0.2);
}

// Pixel indices of each 4-connected region of cover c: one per roof, since
// houses stand at least 2.4 m apart.
std::vector<std::vector<int64_t>> regionsOf(const BigScene& s, TownCover c) {
  const int64_t n = BigScene::kSide;
  std::vector<uint8_t> seen(static_cast<size_t>(n * n), 0);
  std::vector<std::vector<int64_t>> regions;
  for (int64_t start = 0; start < n * n; ++start) {
    if (seen[start] || s.cover[start] != static_cast<uint8_t>(c)) continue;
    std::vector<int64_t> region{start};
    seen[start] = 1;
    for (size_t k = 0; k < region.size(); ++k) {
      const int64_t x = region[k] % n, y = region[k] / n;
      const int64_t next[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const auto& q : next) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= n || q[1] >= n) continue;
        const int64_t i = q[1] * n + q[0];
        if (!seen[i] && s.cover[i] == static_cast<uint8_t>(c)) seen[i] = 1, region.push_back(i);
      }
    }
    regions.push_back(std::move(region));
  }
  return regions;
}

// Of the plane pixels of one roof, the share facing at right angles to the
// roof's most common aspect: the short-end planes of a hip roof, nothing on
// a gable roof. Negative when the roof has too few plane pixels to tell.
double shareOfCrossPlanes(const BigScene& s, const std::vector<int64_t>& region, TownCover c) {
  constexpr double kPi = 3.14159265358979323846;
  std::vector<double> aspects;
  for (const int64_t i : region) {
    const int64_t x = i % BigScene::kSide, y = i / BigScene::kSide;
    if (x < 2 || y < 2 || x >= BigScene::kSide - 2 || y >= BigScene::kSide - 2 || !s.interiorOf(x, y, c)) continue;
    const double baseline = 4.0 * s.options.pixelSize;  // +-2 pixels: 0.8 m
    const double gx = (s.at(x + 2, y) - s.at(x - 2, y)) / baseline, gy = (s.at(x, y + 2) - s.at(x, y - 2)) / baseline;
    if (std::hypot(gx, gy) < 0.3) continue;  // on a ridge: planes mixed
    aspects.push_back(std::atan2(gy, gx));
  }
  if (aspects.size() < 100) return -1.0;
  int bins[36] = {};
  for (const double a : aspects) bins[static_cast<int>((a + kPi) / (2 * kPi) * 36) % 36]++;
  int mode = 0;
  for (int k = 1; k < 36; ++k) {
    if (bins[k] + bins[(k + 1) % 36] + bins[(k + 35) % 36] > bins[mode] + bins[(mode + 1) % 36] + bins[(mode + 35) % 36]) {
      mode = k;
    }
  }
  const double main = -kPi + (mode + 0.5) * (2 * kPi / 36);
  size_t cross = 0;
  for (const double a : aspects) {
    const double d = std::remainder(a - main, kPi);  // in [-pi/2, pi/2]: 0 along the main axis
    cross += std::abs(d) > kPi / 2 - 25 * kPi / 180;
  }
  return static_cast<double>(cross) / aspects.size();
}

TEST(TownGenerator, HipRoofsHaveEndPlanesAndGableRoofsDoNot) {
  const BigScene& s = bigScene();
  for (const TownCover c : {TownCover::kGableRoof, TownCover::kHipRoof}) {
    std::vector<double> shares;
    for (const auto& region : regionsOf(s, c)) {
      const double share = shareOfCrossPlanes(s, region, c);
      if (share >= 0) shares.push_back(share);
    }
    ASSERT_GE(shares.size(), 10u) << "roofs of class " << int(c);
    if (c == TownCover::kGableRoof) {
      EXPECT_LT(median(shares), 0.05);
    } else {
      EXPECT_GT(median(shares), 0.15);
    }
  }
}

TEST(TownGenerator, HolesCoverAboutTheAskedFraction) {
  for (const double f : {0.005, 0.02, 0.1, 0.3, 0.5}) {
    SCOPED_TRACE(::testing::Message() << "holeFraction " << f);
    TownOptions o;
    o.holeFraction = f;
    const double got = fractionNodata(heights(o, 0, 0, 1024, 1024));
    EXPECT_GT(got, f / 2);
    EXPECT_LT(got, f * 2);
  }
  EXPECT_EQ(fractionNodata(bigScene().z), 0.0);
}

TEST(TownGenerator, HolesOnlyReplaceHeightsAndLeaveTheOrthophotoFilled) {
  TownOptions with, without;
  with.holeFraction = 0.1;
  const std::vector<float> zh = heights(with, 100, 100, 400, 300), z0 = heights(without, 100, 100, 400, 300);
  for (size_t k = 0; k < zh.size(); ++k) {
    if (zh[k] != kTownNodata) ASSERT_EQ(zh[k], z0[k]) << k;
  }
  EXPECT_TRUE(sameBytes(colors(with, 100, 100, 400, 300), colors(without, 100, 100, 400, 300)));
}

struct DatasetCloser {
  void operator()(GDALDataset* ds) const { GDALClose(GDALDataset::ToHandle(ds)); }
};
using Dataset = std::unique_ptr<GDALDataset, DatasetCloser>;

Dataset openRaster(const std::string& path) {
  return Dataset(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
}

TEST(TownGenerator, WritesGeoTiffsThatReadBackAsRendered) {
  TownOptions o;
  o.width = 700;  // not a multiple of the 256 blocks, more than one strip
  o.height = 600;
  o.seed = 7;
  o.holeFraction = 0.05;
  o.west = 691234.5;
  o.north = 5401234.25;
  const auto dir = test::tempDir("town_geotiffs");
  const std::string dsmPath = (dir / "dsm.tif").string(), orthoPath = (dir / "ortho.tif").string();
  const Status status = writeTownGeoTiffs(o, dsmPath, orthoPath);
  ASSERT_TRUE(status.isOk()) << status.message();
  EXPECT_FALSE(std::filesystem::exists(dsmPath + ".tmp"));
  EXPECT_FALSE(std::filesystem::exists(orthoPath + ".tmp"));

  Dataset dsm = openRaster(dsmPath), ortho = openRaster(orthoPath);
  ASSERT_TRUE(dsm && ortho);
  for (GDALDataset* ds : {dsm.get(), ortho.get()}) {
    EXPECT_EQ(ds->GetRasterXSize(), 700);
    EXPECT_EQ(ds->GetRasterYSize(), 600);
    double gt[6];
    ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
    EXPECT_EQ(gt[0], o.west);
    EXPECT_EQ(gt[1], 0.2);
    EXPECT_EQ(gt[2], 0.0);
    EXPECT_EQ(gt[3], o.north);
    EXPECT_EQ(gt[4], 0.0);
    EXPECT_EQ(gt[5], -0.2);
    const OGRSpatialReference* srs = ds->GetSpatialRef();
    ASSERT_NE(srs, nullptr);
    ASSERT_NE(srs->GetAuthorityCode(nullptr), nullptr);
    EXPECT_STREQ(srs->GetAuthorityCode(nullptr), "25832");
    int bx = 0, by = 0;
    ds->GetRasterBand(1)->GetBlockSize(&bx, &by);
    EXPECT_EQ(bx, 256);
    EXPECT_EQ(by, 256);
  }
  ASSERT_EQ(dsm->GetRasterCount(), 1);
  GDALRasterBand* band = dsm->GetRasterBand(1);
  EXPECT_EQ(band->GetRasterDataType(), GDT_Float32);
  int hasNodata = 0;
  EXPECT_EQ(band->GetNoDataValue(&hasNodata), -9999.0);
  EXPECT_TRUE(hasNodata);
  ASSERT_EQ(ortho->GetRasterCount(), 3);
  EXPECT_EQ(ortho->GetRasterBand(1)->GetRasterDataType(), GDT_Byte);
  EXPECT_EQ(ortho->GetRasterBand(1)->GetColorInterpretation(), GCI_RedBand);
  EXPECT_STREQ(ortho->GetMetadataItem("INTERLEAVE", "IMAGE_STRUCTURE"), "PIXEL");

  std::vector<float> z(700 * 600);
  ASSERT_EQ(band->RasterIO(GF_Read, 0, 0, 700, 600, z.data(), 700, 600, GDT_Float32, 0, 0, nullptr), CE_None);
  EXPECT_TRUE(sameBytes(z, heights(o, 0, 0, 700, 600)));
  EXPECT_GT(fractionNodata(z), 0.02);
  std::vector<uint8_t> rgb(700 * 600 * 3);
  ASSERT_EQ(ortho->RasterIO(GF_Read, 0, 0, 700, 600, rgb.data(), 700, 600, GDT_Byte, 3, nullptr, 3, 3 * 700, 1,
                            nullptr),
            CE_None);
  EXPECT_TRUE(sameBytes(rgb, colors(o, 0, 0, 700, 600)));
}

TEST(TownGenerator, WritesTheDsmAloneWithoutAnOrthoPath) {
  TownOptions o;
  o.width = 300;
  o.height = 40;
  const auto dir = test::tempDir("town_dsm_only");
  const std::string dsmPath = (dir / "dsm.tif").string();
  const Status status = writeTownGeoTiffs(o, dsmPath, "");
  ASSERT_TRUE(status.isOk()) << status.message();
  Dataset dsm = openRaster(dsmPath);
  ASSERT_TRUE(dsm);
  EXPECT_EQ(dsm->GetRasterCount(), 1);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
}

TEST(TownGenerator, WriteFailsNamingThePathWhenTheFolderIsUnwritable) {
  TownOptions o;
  o.width = 64;
  o.height = 64;
  const std::string path = "/proc/nonexistent/x.tif";
  const Status status = writeTownGeoTiffs(o, path, "/proc/nonexistent/y.tif");
  EXPECT_EQ(status.kind(), StatusKind::kRuntime);
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
}

TEST(TownGenerator, WriteRejectsImpossibleOptions) {
  const auto dir = test::tempDir("town_bad_options");
  const std::string dsmPath = (dir / "dsm.tif").string(), orthoPath = (dir / "ortho.tif").string();
  const auto withOption = [](auto change) {
    TownOptions o;
    o.width = 64;
    o.height = 64;
    change(o);
    return o;
  };
  const TownOptions bad[] = {
      withOption([](TownOptions& o) { o.width = 0; }),
      withOption([](TownOptions& o) { o.height = -3; }),
      withOption([](TownOptions& o) { o.pixelSize = 0.0; }),
      withOption([](TownOptions& o) { o.pixelSize = -0.2; }),
      withOption([](TownOptions& o) { o.pixelSize = std::numeric_limits<double>::quiet_NaN(); }),
      withOption([](TownOptions& o) { o.holeFraction = 0.51; }),
      withOption([](TownOptions& o) { o.holeFraction = -0.01; }),
      withOption([](TownOptions& o) { o.holeFraction = std::numeric_limits<double>::quiet_NaN(); }),
      withOption([](TownOptions& o) { o.epsg = 999999; }),
  };
  for (const TownOptions& o : bad) {
    const Status status = writeTownGeoTiffs(o, dsmPath, orthoPath);
    EXPECT_EQ(status.kind(), StatusKind::kBadInput) << status.message();
    EXPECT_FALSE(status.message().empty());
  }
  EXPECT_EQ(writeTownGeoTiffs(withOption([](TownOptions&) {}), "", orthoPath).kind(), StatusKind::kBadInput);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

}  // namespace
}  // namespace landmesh
