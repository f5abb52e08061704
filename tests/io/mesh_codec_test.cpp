#include "landmesh/io/mesh_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace landmesh {
namespace {

TEST(MeshCodec, MeshRoundTripsExactly) {
  TileMesh m;
  m.positions = {{0.1, 0.2, 0.3}, {1e5 + 0.123456789, -2.5, 480.0001}, {3, 4, std::nextafter(5.0, 6.0)}};
  m.triangles = {{{0, 1, 2}}};
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(packMesh(m, &bytes).isOk());
  TileMesh back;
  ASSERT_TRUE(unpackMesh(bytes, &back).isOk());
  EXPECT_EQ(back, m);
  TileMesh empty, emptyBack;
  ASSERT_TRUE(packMesh(empty, &bytes).isOk());
  ASSERT_TRUE(unpackMesh(bytes, &emptyBack).isOk());
  EXPECT_EQ(emptyBack, empty);
}

TEST(MeshCodec, GridRoundTripsBitForBitWithNaN) {
  HeightGrid g;
  g.width = 3;
  g.height = 2;
  g.xs = {0.25, 0.75, 1.25};
  g.ys = {0.75, 0.25};
  g.z = {1.5f, std::numeric_limits<float>::quiet_NaN(), -9999.0f, 1e30f, -0.0f, 480.125f};
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(packGrid(g, &bytes).isOk());
  HeightGrid back;
  ASSERT_TRUE(unpackGrid(bytes, &back).isOk());
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.xs, g.xs);
  EXPECT_EQ(back.ys, g.ys);
  ASSERT_EQ(back.z.size(), g.z.size());
  EXPECT_EQ(std::memcmp(back.z.data(), g.z.data(), g.z.size() * sizeof(float)), 0);
}

TEST(MeshCodec, CorruptBytesAreAnError) {
  std::vector<uint8_t> junk(64, 0x5a);
  TileMesh m;
  HeightGrid g;
  EXPECT_EQ(unpackMesh(junk, &m).kind(), StatusKind::kRuntime);
  EXPECT_EQ(unpackGrid(junk, &g).kind(), StatusKind::kRuntime);
  // A grid's bytes are not a mesh.
  g.width = g.height = 1;
  g.xs = {0};
  g.ys = {0};
  g.z = {1};
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(packGrid(g, &bytes).isOk());
  EXPECT_FALSE(unpackMesh(bytes, &m).isOk());
}

}  // namespace
}  // namespace landmesh
