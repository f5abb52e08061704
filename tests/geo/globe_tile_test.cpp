// placeOnGlobe: every vertex, taken back through its tile's frame, is where
// PROJ (called directly) puts its (easting, northing, height).
#include "landmesh/geo/globe_tile.hpp"

#include <gtest/gtest.h>
#include <proj.h>

#include <cmath>

namespace landmesh {
namespace {

TEST(GlobeTile, VerticesLandWherePROJPutsThem) {
  PJ_CONTEXT* ctx = proj_context_create();
  PJ* s = proj_create(ctx, "EPSG:32632+5773");
  const std::string wkt = proj_as_wkt(ctx, s, PJ_WKT2_2019, nullptr);
  PJ* op = proj_create_crs_to_crs(ctx, "EPSG:32632+5773", "EPSG:4978", nullptr);
  PJ* gis = proj_normalize_for_visualization(ctx, op);
  const double x0 = 500000, y0 = 5300000;
  Georeference geo;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wkt, {}, x0, y0, x0 + 100000, y0 + 10000, &geo).isOk());
  // A 6.4 km tile far east in the run, with a sloped surface.
  TileMesh mesh;
  const Rect core{90000, 3200, 96400, 9600};
  for (int j = 0; j <= 8; ++j)
    for (int i = 0; i <= 8; ++i) {
      const double x = core.xmin + 800.0 * i, y = core.ymin + 800.0 * j;
      mesh.positions.push_back({x, y, 200 + 0.01 * x + 0.02 * y});
    }
  for (uint32_t j = 0; j < 8; ++j)
    for (uint32_t i = 0; i < 8; ++i) {
      const uint32_t a = j * 9 + i;
      mesh.triangles.push_back({{a, a + 1, a + 10}});
      mesh.triangles.push_back({{a, a + 10, a + 9}});
    }
  GlobeTile tile;
  ASSERT_TRUE(placeOnGlobe(mesh, core, x0, y0, geo, &tile).isOk());
  ASSERT_EQ(tile.mesh.positions.size(), mesh.positions.size());
  EXPECT_EQ(tile.mesh.triangles, mesh.triangles);
  double worst = 0;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    const PJ_COORD c = proj_trans(gis, PJ_FWD, proj_coord(x0 + p.x, y0 + p.y, p.z, 0));
    const Vec3 e = toEcef(tile.frame, tile.mesh.positions[i]);
    worst = std::max(worst, std::hypot(e.x - c.xyz.x, e.y - c.xyz.y, e.z - c.xyz.z));
    const Vec3& l = tile.mesh.positions[i];
    EXPECT_TRUE(l.x >= tile.lo.x && l.y >= tile.lo.y && l.z >= tile.lo.z && l.x <= tile.hi.x && l.y <= tile.hi.y &&
                l.z <= tile.hi.z);
    // Small numbers: within the tile's half diagonal of its centre.
    EXPECT_LT(std::hypot(l.x, l.y, l.z), 5000.0);
  }
  EXPECT_LT(worst, 1e-6);
  // The frame's up is the vertical: the tile's corners sag below its
  // centre's horizon by about d^2 / 2R (4.5 km: 1.6 m) beside the slope.
  EXPECT_GT(tile.hi.z - tile.lo.z, 0.01 * 6400 + 0.02 * 6400 - 5);
  // An empty mesh: an empty box, a frame at the core's centre.
  GlobeTile none;
  ASSERT_TRUE(placeOnGlobe(TileMesh{}, core, x0, y0, geo, &none).isOk());
  EXPECT_TRUE(none.empty());
  const PJ_COORD c = proj_trans(gis, PJ_FWD, proj_coord(x0 + 93200, y0 + 6400, 0, 0));
  EXPECT_LT(std::hypot(none.frame.origin.x - c.xyz.x, none.frame.origin.y - c.xyz.y, none.frame.origin.z - c.xyz.z), 1e-6);
  proj_destroy(gis);
  proj_destroy(op);
  proj_destroy(s);
  proj_context_destroy(ctx);
}

}  // namespace
}  // namespace landmesh
