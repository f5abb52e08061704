#include "landmesh/tiling/tile_plan.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace landmesh {
namespace {

TilePlan plan(int64_t W, int64_t H, int64_t C, int64_t mu, int64_t s) {
  TilePlan p;
  EXPECT_TRUE(makeTilePlan(W, H, {C, mu, s}, &p).isOk());
  return p;
}

// Cores must partition the sampled raster: every sampled pixel in exactly one core.
void expectCoresPartition(const TilePlan& p) {
  std::vector<int> hits(static_cast<std::size_t>(p.Ws * p.Hs), 0);
  for (int64_t i = 0; i < p.tileCount(); ++i) {
    PixelRect c = p.core(p.keyOf(i));
    ASSERT_GT(c.width(), 0);
    ASSERT_GT(c.height(), 0);
    for (int64_t y = c.y0; y < c.y1; ++y)
      for (int64_t x = c.x0; x < c.x1; ++x) ++hits[static_cast<std::size_t>(y * p.Ws + x)];
  }
  for (int h : hits) ASSERT_EQ(h, 1);
}

TEST(TilePlan, DivisibleRaster) {
  TilePlan p = plan(1024, 512, 256, 8, 1);
  EXPECT_EQ(p.Cs, 256);
  EXPECT_EQ(p.Ws, 1024);
  EXPECT_EQ(p.Hs, 512);
  EXPECT_EQ(p.Nw, 4);
  EXPECT_EQ(p.Nh, 2);
  EXPECT_EQ(p.C0, 272);
  EXPECT_EQ(p.C1, 264);
  EXPECT_EQ(p.C2, 264);
  EXPECT_EQ(p.C3, 264);
  EXPECT_EQ(p.window({0, 0}).width(), p.C1);
  EXPECT_EQ(p.window({0, 1}).width(), p.C0);
  EXPECT_EQ(p.window({0, 3}).width(), p.C2);
  EXPECT_EQ(p.window({1, 0}).height(), p.C3);
  expectCoresPartition(p);
}

TEST(TilePlan, NonDivisibleRaster) {
  TilePlan p = plan(1000, 700, 256, 8, 1);
  EXPECT_EQ(p.Nw, 4);
  EXPECT_EQ(p.Nh, 3);
  EXPECT_EQ(p.C2, 1000 - 256 * 3 + 8);
  EXPECT_EQ(p.C3, 700 - 256 * 2 + 8);
  EXPECT_EQ(p.window({2, 3}).width(), p.C2);
  EXPECT_EQ(p.window({2, 3}).height(), p.C3);
  EXPECT_EQ(p.core({2, 3}), (PixelRect{768, 512, 1000, 700}));
  expectCoresPartition(p);
}

TEST(TilePlan, RasterSmallerThanOneTileHasNoOverlap) {
  TilePlan p = plan(100, 60, 256, 8, 1);
  EXPECT_EQ(p.Nw, 1);
  EXPECT_EQ(p.Nh, 1);
  EXPECT_EQ(p.window({0, 0}), (PixelRect{0, 0, 100, 60}));
  EXPECT_EQ(p.meshWindow({0, 0}), (PixelRect{0, 0, 100, 60}));
  expectCoresPartition(p);
}

TEST(TilePlan, SamplingRoundsUp) {
  TilePlan p = plan(1001, 999, 255, 4, 2);
  EXPECT_EQ(p.Cs, 128);  // ceil(255/2)
  EXPECT_EQ(p.Ws, 501);  // ceil(1001/2)
  EXPECT_EQ(p.Hs, 500);
  EXPECT_EQ(p.Nw, 4);    // ceil(501/128)
  EXPECT_EQ(p.Nh, 4);
  EXPECT_EQ(p.C2, 501 - 128 * 3 + 4);
  // The last sampled column covers a single original column.
  EXPECT_EQ(p.toOriginal(p.core({0, 3})).x1, 1001);
  expectCoresPartition(p);
}

TEST(TilePlan, SamplingThree) {
  TilePlan p = plan(100, 100, 10, 1, 3);
  EXPECT_EQ(p.Cs, 4);
  EXPECT_EQ(p.Ws, 34);
  EXPECT_EQ(p.Nw, 9);
  EXPECT_EQ(p.C2, 34 - 4 * 8 + 1);
  expectCoresPartition(p);
}

TEST(TilePlan, OverlapZero) {
  TilePlan p = plan(512, 512, 128, 0, 1);
  EXPECT_EQ(p.C0, 128);
  EXPECT_EQ(p.C1, 128);
  EXPECT_EQ(p.window({1, 1}), p.core({1, 1}));
  // The meshed window still reaches one pixel over each seam.
  EXPECT_EQ(p.meshWindow({1, 1}), (PixelRect{127, 127, 257, 257}));
  expectCoresPartition(p);
}

TEST(TilePlan, SingleRowAndSingleColumn) {
  TilePlan row = plan(1000, 50, 128, 4, 1);
  EXPECT_EQ(row.Nh, 1);
  EXPECT_EQ(row.Nw, 8);
  EXPECT_EQ(row.window({0, 3}).height(), 50);  // no vertical overlap
  expectCoresPartition(row);
  TilePlan col = plan(50, 1000, 128, 4, 1);
  EXPECT_EQ(col.Nw, 1);
  EXPECT_EQ(col.Nh, 8);
  EXPECT_EQ(col.window({3, 0}).width(), 50);
  expectCoresPartition(col);
}

TEST(TilePlan, TinyBoundaryTile) {
  TilePlan p = plan(257, 258, 128, 4, 1);
  EXPECT_EQ(p.Nw, 3);
  EXPECT_EQ(p.core({0, 2}).width(), 1);
  EXPECT_EQ(p.core({2, 0}).height(), 2);
  EXPECT_EQ(p.C2, 1 + 4);
  expectCoresPartition(p);
}

TEST(TilePlan, RejectsBadOptions) {
  TilePlan p;
  EXPECT_EQ(makeTilePlan(100, 100, {0, 0, 1}, &p).kind(), StatusKind::kBadInput);
  EXPECT_EQ(makeTilePlan(100, 100, {64, -1, 1}, &p).kind(), StatusKind::kBadInput);
  EXPECT_EQ(makeTilePlan(100, 100, {64, 0, 0}, &p).kind(), StatusKind::kBadInput);
  Status tooWide = makeTilePlan(100, 100, {64, 33, 1}, &p);
  EXPECT_EQ(tooWide.kind(), StatusKind::kBadInput);
  EXPECT_NE(tooWide.message().find("--overlap"), std::string::npos);
  EXPECT_TRUE(makeTilePlan(100, 100, {64, 32, 1}, &p).isOk());
  EXPECT_EQ(makeTilePlan(0, 100, {64, 4, 1}, &p).kind(), StatusKind::kBadInput);
}

}  // namespace
}  // namespace landmesh
