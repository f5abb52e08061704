// fillSmallHoles: exact small cases, the size rule, open sides, and the
// window contract (any window with a margin of maxAcross gives the whole
// raster's heights, bit for bit) on random rasters with holes of every size.
#include "landmesh/fill/fill_small_holes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace landmesh {
namespace {

const float kNan = std::numeric_limits<float>::quiet_NaN();

struct Raster {
  int w = 0, h = 0;
  std::vector<float> z;
  float& at(int c, int r) { return z[static_cast<std::size_t>(r) * w + c]; }
};

Raster plane(int w, int h, double a, double b, double c) {
  Raster r{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) r.at(i, j) = static_cast<float>(a * i + b * j + c);
  return r;
}

void punch(Raster& r, int c0, int r0, int c1, int r1) {  // inclusive rectangle
  for (int j = r0; j <= r1; ++j)
    for (int i = c0; i <= c1; ++i) r.at(i, j) = kNan;
}

TEST(FillSmallHoles, OnePixelHoleIsTheMeanOfItsFourNeighbours) {
  Raster r{5, 5, std::vector<float>(25, 0.0f)};
  for (int k = 0; k < 25; ++k) r.z[static_cast<std::size_t>(k)] = static_cast<float>(k * k % 7);
  r.at(2, 2) = kNan;
  const double expected = (double(r.at(1, 2)) + r.at(3, 2) + r.at(2, 1) + r.at(2, 3)) / 4.0;
  std::vector<uint8_t> mask(25, 0);
  EXPECT_EQ(fillSmallHoles(r.z.data(), 5, 5, 1, {}, mask.data()), 1);
  EXPECT_EQ(r.at(2, 2), static_cast<float>(expected));
  EXPECT_EQ(mask[12], 1);
  EXPECT_EQ(std::count(mask.begin(), mask.end(), 1), 1);
}

TEST(FillSmallHoles, APlaneIsFilledExactly) {
  // The discrete Laplacian of a linear function is zero: the harmonic fill
  // of a hole in a plane is the plane.
  Raster r = plane(20, 16, 0.7, -1.3, 250.0);
  const Raster truth = r;
  punch(r, 4, 3, 9, 7);    // 6 x 5
  punch(r, 12, 10, 13, 10);  // 2 x 1
  EXPECT_EQ(fillSmallHoles(r.z.data(), r.w, r.h, 6, {}), 30 + 2);
  for (std::size_t k = 0; k < r.z.size(); ++k) EXPECT_NEAR(r.z[k], truth.z[k], 2e-4) << k;
}

TEST(FillSmallHoles, HolesWiderThanMaxAcrossStayOpen) {
  Raster r = plane(30, 30, 0.1, 0.2, 10.0);
  punch(r, 2, 2, 5, 2);     // 4 x 1: filled at 4
  punch(r, 10, 10, 14, 10);  // 5 x 1: open at 4
  punch(r, 20, 20, 20, 24);  // 1 x 5: open at 4
  // An L of 4 x 4 bounding box (7 pixels): filled at 4.
  punch(r, 2, 20, 2, 23);
  punch(r, 3, 23, 5, 23);
  EXPECT_EQ(fillSmallHoles(r.z.data(), r.w, r.h, 4, {}), 4 + 7);
  EXPECT_FALSE(std::isnan(r.at(5, 2)));
  EXPECT_TRUE(std::isnan(r.at(12, 10)));
  EXPECT_TRUE(std::isnan(r.at(20, 22)));
  EXPECT_FALSE(std::isnan(r.at(2, 20)));
  EXPECT_FALSE(std::isnan(r.at(5, 23)));
  // Diagonal neighbours are separate holes (4-connectivity): each is 1 x 1.
  Raster d = plane(6, 6, 1, 1, 0);
  d.at(2, 2) = kNan, d.at(3, 3) = kNan;
  EXPECT_EQ(fillSmallHoles(d.z.data(), d.w, d.h, 1, {}), 2);
  // Off: nothing.
  Raster o = plane(6, 6, 1, 1, 0);
  o.at(2, 2) = kNan;
  EXPECT_EQ(fillSmallHoles(o.z.data(), o.w, o.h, 0, {}), 0);
  EXPECT_TRUE(std::isnan(o.at(2, 2)));
}

TEST(FillSmallHoles, RasterEdgeIsAFreeBoundaryAndOpenSidesLeaveHolesOpen) {
  Raster r = plane(10, 8, 0.5, 0.25, 3.0);
  r.at(0, 4) = kNan;  // on the west edge
  r.at(5, 0) = kNan;  // on the north edge
  Raster cut = r;
  EXPECT_EQ(fillSmallHoles(r.z.data(), r.w, r.h, 1, {}), 2);
  EXPECT_EQ(r.at(0, 4), static_cast<float>((double(r.at(1, 4)) + r.at(0, 3) + r.at(0, 5)) / 3.0));
  // The same array as a window cut on its west side: the west hole may
  // continue beyond it, so it stays open; the north one is still filled.
  EXPECT_EQ(fillSmallHoles(cut.z.data(), cut.w, cut.h, 1, OpenSides{true, false, false, false}), 1);
  EXPECT_TRUE(std::isnan(cut.at(0, 4)));
  EXPECT_FALSE(std::isnan(cut.at(5, 0)));
}

TEST(FillSmallHoles, FilledHeightsStayWithinTheRimsRangeAndHolesWithoutRimStayOpen) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> height(-20.0f, 80.0f);
  Raster r{12, 12, std::vector<float>(144)};
  for (float& v : r.z) v = height(rng);
  punch(r, 3, 3, 8, 8);
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 3; i <= 8; ++i) {
    for (float v : {r.at(i, 2), r.at(i, 9), r.at(2, i), r.at(9, i)}) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  }
  EXPECT_EQ(fillSmallHoles(r.z.data(), r.w, r.h, 6, {}), 36);
  for (int j = 3; j <= 8; ++j)
    for (int i = 3; i <= 8; ++i) {
      EXPECT_GE(r.at(i, j), lo);
      EXPECT_LE(r.at(i, j), hi);
    }
  // Each filled pixel is the mean of its four neighbours (the harmonic
  // condition), to the float rounding.
  for (int j = 3; j <= 8; ++j)
    for (int i = 3; i <= 8; ++i)
      EXPECT_NEAR(r.at(i, j), (double(r.at(i - 1, j)) + r.at(i + 1, j) + r.at(i, j - 1) + r.at(i, j + 1)) / 4, 1e-4);
  std::vector<float> none(9, kNan);
  EXPECT_EQ(fillSmallHoles(none.data(), 3, 3, 5, {}), 0);
  for (float v : none) EXPECT_TRUE(std::isnan(v));
}

// A rough random surface with holes of every size up to 3 x maxAcross, some
// of them touching the raster's edges, and a large lake.
Raster randomScene(std::mt19937& rng, int w, int h, int maxAcross) {
  Raster r{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
  std::uniform_real_distribution<float> noise(-0.5f, 0.5f);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) r.at(i, j) = 100.0f + 0.05f * i - 0.03f * j + ((i / 9 + j / 7) % 3) * 4.0f + noise(rng);
  std::uniform_int_distribution<int> size(1, 3 * maxAcross);
  const int holes = w * h / 60;
  for (int n = 0; n < holes; ++n) {
    const int hw = std::uniform_int_distribution<int>(1, size(rng))(rng), hh = size(rng) % (maxAcross + 2) + 1;
    const int c = std::uniform_int_distribution<int>(-2, w - 1)(rng), rr = std::uniform_int_distribution<int>(-2, h - 1)(rng);
    for (int j = std::max(0, rr); j < std::min(h, rr + hh); ++j)
      for (int i = std::max(0, c); i < std::min(w, c + hw); ++i)
        if ((i * 31 + j * 17 + n) % 5 != 0) r.at(i, j) = kNan;  // ragged holes
  }
  punch(r, w / 3, h / 3, w / 3 + 4 * maxAcross + 3, h / 3 + 3 * maxAcross + 2);  // a lake
  return r;
}

TEST(FillSmallHoles, AnyWindowWithTheMarginGivesTheWholeRastersHeightsBitForBit) {
  std::mt19937 rng(2028);
  for (int maxAcross : {1, 2, 3, 5, 8}) {
    const Raster scene = randomScene(rng, 160, 120, maxAcross);
    Raster whole = scene;
    std::vector<uint8_t> wholeMask(whole.z.size(), 0);
    const int64_t filledWhole = fillSmallHoles(whole.z.data(), whole.w, whole.h, maxAcross, {}, wholeMask.data());
    int64_t open = 0;
    for (float v : whole.z) open += std::isnan(v);
    ASSERT_GT(filledWhole, 50) << maxAcross;
    ASSERT_GT(open, 50) << maxAcross;  // larger holes and the lake stay open
    int64_t thinMarginDiffers = 0;
    for (int trial = 0; trial < 60; ++trial) {
      const int x0 = std::uniform_int_distribution<int>(0, scene.w - 1)(rng);
      const int y0 = std::uniform_int_distribution<int>(0, scene.h - 1)(rng);
      const int x1 = std::uniform_int_distribution<int>(x0 + 1, scene.w)(rng);
      const int y1 = std::uniform_int_distribution<int>(y0 + 1, scene.h)(rng);
      const int w = x1 - x0, h = y1 - y0;
      std::vector<float> win(static_cast<std::size_t>(w) * h);
      for (int j = 0; j < h; ++j)
        std::memcpy(&win[static_cast<std::size_t>(j) * w], &scene.z[static_cast<std::size_t>(y0 + j) * scene.w + x0],
                    sizeof(float) * static_cast<std::size_t>(w));
      const OpenSides sides{x0 > 0, x1 < scene.w, y0 > 0, y1 < scene.h};
      std::vector<uint8_t> mask(win.size(), 0);
      fillSmallHoles(win.data(), w, h, maxAcross, sides, mask.data());
      // The pixels at least maxAcross from every open side.
      for (int j = sides.north ? maxAcross : 0; j < h - (sides.south ? maxAcross : 0); ++j)
        for (int i = sides.west ? maxAcross : 0; i < w - (sides.east ? maxAcross : 0); ++i) {
          const std::size_t g = static_cast<std::size_t>(y0 + j) * scene.w + static_cast<std::size_t>(x0 + i);
          const float a = win[static_cast<std::size_t>(j) * w + i], b = whole.z[g];
          ASSERT_TRUE(std::memcmp(&a, &b, sizeof a) == 0)
              << "maxAcross " << maxAcross << " window [" << x0 << "," << x1 << ") x [" << y0 << "," << y1
              << ") pixel " << x0 + i << "," << y0 + j << ": " << a << " against " << b;
          ASSERT_EQ(mask[static_cast<std::size_t>(j) * w + i], wholeMask[g]);
        }
      // One pixel less of margin is not enough: somewhere a small hole then
      // reaches the window's cut and stays open (or a wide one looks small).
      if (maxAcross > 1)
        for (int j = sides.north ? maxAcross - 1 : 0; j < h - (sides.south ? maxAcross - 1 : 0); ++j)
          for (int i = sides.west ? maxAcross - 1 : 0; i < w - (sides.east ? maxAcross - 1 : 0); ++i) {
            const std::size_t g = static_cast<std::size_t>(y0 + j) * scene.w + static_cast<std::size_t>(x0 + i);
            thinMarginDiffers += mask[static_cast<std::size_t>(j) * w + i] != wholeMask[g];
          }
    }
    if (maxAcross > 1) EXPECT_GT(thinMarginDiffers, 0) << maxAcross;
  }
}

}  // namespace
}  // namespace landmesh
