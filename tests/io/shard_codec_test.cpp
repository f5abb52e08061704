#include "landmesh/io/shard_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace landmesh {
namespace {

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

SeamSides randomSides(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  SeamSides sides;
  for (int s = 0; s < 4; ++s) {
    if (s == 2) continue;  // a side without a neighbour stays empty
    sides[s].resize(1 + rng() % 50);
    for (SeamPoint& p : sides[s]) {
      p.position = {u(rng), u(rng), u(rng)};
      p.slideMin = u(rng);
      p.slideMax = std::nextafter(p.slideMin, 1e9);
      p.connectedToNext = rng() % 2;
    }
  }
  sides[0][0].position.z = -0.0;
  return sides;
}

TEST(ShardCodec, SeamSidesComeBackBitForBit) {
  std::mt19937 rng(7);
  const SeamSides sides = randomSides(rng);
  std::string bytes;
  ASSERT_TRUE(packSeamSides({3, 9}, sides, &bytes).isOk());
  TileKey key;
  SeamSides back;
  ASSERT_TRUE(unpackSeamSides(bytes, &key, &back).isOk());
  EXPECT_EQ(key, (TileKey{3, 9}));
  for (int s = 0; s < 4; ++s) {
    ASSERT_EQ(back[s].size(), sides[s].size());
    for (std::size_t i = 0; i < sides[s].size(); ++i) {
      EXPECT_TRUE(sameBits(back[s][i].position.x, sides[s][i].position.x));
      EXPECT_TRUE(sameBits(back[s][i].position.y, sides[s][i].position.y));
      EXPECT_TRUE(sameBits(back[s][i].position.z, sides[s][i].position.z));
      EXPECT_TRUE(sameBits(back[s][i].slideMin, sides[s][i].slideMin));
      EXPECT_TRUE(sameBits(back[s][i].slideMax, sides[s][i].slideMax));
      EXPECT_EQ(back[s][i].connectedToNext, sides[s][i].connectedToNext);
    }
  }
  EXPECT_TRUE(std::signbit(back[0][0].position.z));
}

LodPiece randomPiece(std::mt19937& rng, bool textured) {
  std::uniform_real_distribution<double> u(0, 500);
  LodPiece p;
  p.key = {5, 2};
  for (int i = 0; i < 300; ++i) p.mesh.positions.push_back({u(rng), u(rng), u(rng)});
  for (uint32_t i = 0; i + 2 < 300; i += 3) p.mesh.triangles.push_back({{i, i + 1, i + 2}});
  p.core = {10.5, 20.25, 110.5, 120.25};
  p.px0 = 256;
  p.py0 = 512;
  p.pw = 17;
  p.ph = 13;
  for (int i = 0; i < p.pw * p.ph; ++i) p.z.push_back(i % 7 == 0 ? std::numeric_limits<float>::quiet_NaN() : float(u(rng)));
  for (int i = 0; i < p.pw; ++i) p.xs.push_back(u(rng));
  for (int i = 0; i < p.ph; ++i) p.ys.push_back(u(rng));
  if (textured) {
    p.tw = 9;
    p.th = 7;
    for (int i = 0; i < p.tw * p.th * 3; ++i) p.rgb.push_back(static_cast<uint8_t>(rng()));
  }
  return p;
}

TEST(ShardCodec, LodPiecesComeBackBitForBit) {
  std::mt19937 rng(11);
  for (bool textured : {true, false}) {
    const LodPiece p = randomPiece(rng, textured);
    std::string bytes;
    ASSERT_TRUE(packLodPiece(p, &bytes).isOk());
    LodPiece q;
    ASSERT_TRUE(unpackLodPiece(bytes, &q).isOk());
    EXPECT_EQ(q.key, p.key);
    EXPECT_TRUE(sameBits(q.mesh.positions, p.mesh.positions));
    EXPECT_TRUE(q.mesh.colors.empty());
    EXPECT_EQ(q.mesh.triangles, p.mesh.triangles);
    EXPECT_EQ(q.core, p.core);
    EXPECT_EQ(q.px0, p.px0);
    EXPECT_EQ(q.py0, p.py0);
    EXPECT_EQ(q.pw, p.pw);
    EXPECT_EQ(q.ph, p.ph);
    EXPECT_TRUE(sameBits(q.z, p.z));  // NaN heights (nodata) included
    EXPECT_TRUE(sameBits(q.xs, p.xs));
    EXPECT_TRUE(sameBits(q.ys, p.ys));
    EXPECT_EQ(q.rgb, p.rgb);
    EXPECT_EQ(q.tw, p.tw);
    EXPECT_EQ(q.th, p.th);
  }
}

TEST(ShardCodec, TruncatedAlteredOrForeignBytesAreRefused) {
  std::mt19937 rng(3);
  std::string seam, piece;
  ASSERT_TRUE(packSeamSides({1, 1}, randomSides(rng), &seam).isOk());
  ASSERT_TRUE(packLodPiece(randomPiece(rng, true), &piece).isOk());
  TileKey key;
  SeamSides sides;
  LodPiece p;
  for (std::size_t cut : {std::size_t{0}, std::size_t{3}, std::size_t{16}, seam.size() / 2, seam.size() - 1})
    EXPECT_FALSE(unpackSeamSides(seam.substr(0, cut), &key, &sides).isOk()) << cut;
  std::string altered = piece;
  altered[altered.size() / 2] ^= 0x40;
  EXPECT_FALSE(unpackLodPiece(altered, &p).isOk());
  EXPECT_FALSE(unpackLodPiece(seam, &p).isOk());  // a seam image is not a piece
  const Status s = unpackSeamSides(piece, &key, &sides);
  EXPECT_EQ(s.kind(), StatusKind::kRuntime);
  EXPECT_NE(s.message().find("not a landmesh seam image"), std::string::npos);
}

}  // namespace
}  // namespace landmesh
