// East-north-up frames: orthonormal, pointing where they say, and the
// transforms between them exact to double rounding.
#include "landmesh/geo/local_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace landmesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ECEF of a geodetic point on WGS 84 (the textbook formula).
Vec3 geodeticToEcef(double lonDeg, double latDeg, double h) {
  const double e2 = kWgs84F * (2 - kWgs84F);
  const double lon = lonDeg * kPi / 180, lat = latDeg * kPi / 180;
  const double n = kWgs84A / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  return {(n + h) * std::cos(lat) * std::cos(lon), (n + h) * std::cos(lat) * std::sin(lon),
          (n * (1 - e2) + h) * std::sin(lat)};
}

double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

TEST(LocalFrame, EastNorthUpIsOrthonormalAndGeodetic) {
  for (double lat : {-89.9, -45.0, 0.0, 10.0, 46.6, 52.1, 89.99}) {
    for (double lon : {-179.0, -3.0, 0.0, 5.3, 9.0, 120.0}) {
      SCOPED_TRACE(testing::Message() << "lon " << lon << " lat " << lat);
      const Vec3 p = geodeticToEcef(lon, lat, 0);
      const LocalFrame f = eastNorthUpAt(p);
      EXPECT_NEAR(dot(f.east, f.east), 1, 1e-15);
      EXPECT_NEAR(dot(f.north, f.north), 1, 1e-15);
      EXPECT_NEAR(dot(f.up, f.up), 1, 1e-15);
      EXPECT_NEAR(dot(f.east, f.north), 0, 1e-15);
      EXPECT_NEAR(dot(f.east, f.up), 0, 1e-15);
      EXPECT_NEAR(dot(f.north, f.up), 0, 1e-15);
      // Right-handed: east x north = up.
      const Vec3 c{f.east.y * f.north.z - f.east.z * f.north.y, f.east.z * f.north.x - f.east.x * f.north.z,
                   f.east.x * f.north.y - f.east.y * f.north.x};
      EXPECT_NEAR(dot(c, f.up), 1, 1e-15);
      // On the ellipsoid, up is the geodetic normal; east and north point
      // along increasing longitude and latitude.
      const double la = lat * kPi / 180, lo = lon * kPi / 180;
      const Vec3 normal{std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
      EXPECT_NEAR(dot(f.up, normal), 1, 1e-14);
      const Vec3 toEast = geodeticToEcef(lon + 1e-6, lat, 0), toNorth = geodeticToEcef(lon, lat + 1e-6, 0);
      EXPECT_GT(toLocal(f, toEast).x, 0);
      EXPECT_GT(toLocal(f, toNorth).y, 0);
      // 10 km above, the normal still points within 1e-5 rad of the geodetic one.
      const LocalFrame high = eastNorthUpAt(geodeticToEcef(lon, lat, 10000));
      EXPECT_GT(dot(high.up, normal), std::cos(1e-5));
    }
  }
}

TEST(LocalFrame, RoundTripsAndGeodeticHeight) {
  const LocalFrame f = eastNorthUpAt(geodeticToEcef(9.0, 47.8, 400));
  const Vec3 p = geodeticToEcef(9.6, 47.3, 1234.5);
  const Vec3 back = toEcef(f, toLocal(f, p));
  EXPECT_NEAR(back.x, p.x, 1e-8);
  EXPECT_NEAR(back.y, p.y, 1e-8);
  EXPECT_NEAR(back.z, p.z, 1e-8);
  const Geodetic g = ecefToGeodetic(p);
  EXPECT_NEAR(g.lonDeg, 9.6, 1e-11);
  EXPECT_NEAR(g.latDeg, 47.3, 1e-11);
  EXPECT_NEAR(g.height, 1234.5, 1e-6);
  // The frame's up is the local vertical (to the 2e-7 rad its origin's
  // 400 m height tilts it): a point 100 m straight up is at (0, 0, 100).
  const Vec3 up = toLocal(f, geodeticToEcef(9.0, 47.8, 500));
  EXPECT_NEAR(up.x, 0, 1e-4);
  EXPECT_NEAR(up.y, 0, 1e-4);
  EXPECT_NEAR(up.z, 100, 1e-6);
}

// The 3D Tiles chain: root's frameToEcef times each child's relative
// transform gives the child's own frameToEcef.
TEST(LocalFrame, RelativeTransformsComposeToTheChildsFrame) {
  const LocalFrame root = eastNorthUpAt(geodeticToEcef(9.0, 47.8, 0));
  const LocalFrame mid = eastNorthUpAt(geodeticToEcef(9.4, 47.9, 300));
  const LocalFrame leaf = eastNorthUpAt(geodeticToEcef(9.55, 48.0, 520));
  const Matrix4 a = frameToEcef(root), b = relativeTransform(root, mid), c = relativeTransform(mid, leaf);
  for (const Vec3 local : {Vec3{0, 0, 0}, Vec3{120.5, -33.25, 7}, Vec3{-4000, 2500, -60}}) {
    const Vec3 chained = applyTransform(a, applyTransform(b, applyTransform(c, local)));
    const Vec3 direct = toEcef(leaf, local);
    EXPECT_NEAR(chained.x, direct.x, 1e-7);
    EXPECT_NEAR(chained.y, direct.y, 1e-7);
    EXPECT_NEAR(chained.z, direct.z, 1e-7);
  }
  // A frame relative to itself is the identity.
  const Matrix4 id = relativeTransform(mid, mid);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(id[i], (i % 5 == 0) ? 1.0 : 0.0, 1e-12) << i;
}

}  // namespace
}  // namespace landmesh
