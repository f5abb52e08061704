// The PROJ adapter: which transformation a DSM's CRS gets, the one-line
// refusals, and the points it gives, compared with PROJ called directly.
#include "landmesh/geo/georeference.hpp"

#include <gtest/gtest.h>
#include <proj.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "landmesh/geo/local_frame.hpp"

namespace landmesh {
namespace {

// ECEF of (E, N, H) in `crs` by PROJ's own choice (proj_create_crs_to_crs),
// GIS axis order.
Vec3 projDirect(const std::string& crs, const Vec3& enh) {
  PJ_CONTEXT* ctx = proj_context_create();
  proj_log_level(ctx, PJ_LOG_NONE);
  PJ* op = proj_create_crs_to_crs(ctx, crs.c_str(), "EPSG:4978", nullptr);
  PJ* gis = op ? proj_normalize_for_visualization(ctx, op) : nullptr;
  Vec3 out{NAN, NAN, NAN};
  if (gis) {
    const PJ_COORD c = proj_trans(gis, PJ_FWD, proj_coord(enh.x, enh.y, enh.z, 0));
    out = {c.xyz.x, c.xyz.y, c.xyz.z};
  }
  proj_destroy(gis);
  proj_destroy(op);
  proj_context_destroy(ctx);
  return out;
}

bool gridInstalled(const char* name) { return proj_grid_info(name).filename[0] != '\0'; }

double distance(const Vec3& a, const Vec3& b) { return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z); }

// The WKT GDAL would give for "EPSG:N" (what a GeoTIFF's CRS reaches the adapter as).
std::string wktOf(const std::string& crs) {
  PJ_CONTEXT* ctx = proj_context_create();
  PJ* p = proj_create(ctx, crs.c_str());
  std::string wkt = p ? proj_as_wkt(ctx, p, PJ_WKT1_GDAL, nullptr) : "";
  proj_destroy(p);
  proj_context_destroy(ctx);
  return wkt;
}

// A 100 km stretch of UTM 32N (Bavaria/Baden-Wuerttemberg, geoid ~48 m).
constexpr double kW = 500000, kS = 5300000, kE = 600000, kN = 5310000;

TEST(Georeference, CompoundUtmWithEgm96AppliesTheGeoid) {
  Georeference g;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:32632+5773"), {}, kW, kS, kE, kN, &g).isOk());
  EXPECT_EQ(g.horizontal, "EPSG:32632 (WGS 84 / UTM zone 32N)");
  EXPECT_EQ(g.vertical, "EPSG:5773 (EGM96 height)");
  EXPECT_EQ(g.verticalSource, "crs");
  ASSERT_EQ(g.grids.size(), 1u);
  EXPECT_EQ(g.grids[0], "us_nga_egm96_15.tif");
  std::vector<Vec3> in{{kW, kS, 0}, {kE, kN, 350.25}, {550000.5, 5305000.5, -12}}, out(3);
  ASSERT_TRUE(projectToEcef(g, in.data(), in.size(), out.data()).isOk());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_LT(distance(out[i], projDirect("EPSG:32632+5773", in[i])), 1e-6) << i;
    // The geoid lies about 48 m above the ellipsoid there: the point is
    // that much higher than the same height taken as ellipsoidal.
    const Vec3 ellipsoidal = projDirect("EPSG:32632", in[i]);
    const double lift = ecefToGeodetic(out[i]).height - ecefToGeodetic(ellipsoidal).height;
    EXPECT_GT(lift, 45) << i;
    EXPECT_LT(lift, 52) << i;
  }
}

TEST(Georeference, HorizontalOnlyCrsTakesHeightsAsEllipsoidalAndSaysSo) {
  Georeference g;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:2154"), {}, 870000, 6617000, 870100, 6617063, &g).isOk());
  EXPECT_EQ(g.vertical, "ellipsoidal");
  EXPECT_EQ(g.verticalSource, "assumed");
  const Vec3 p{870050, 6617030, 212.5};
  Vec3 out;
  ASSERT_TRUE(projectToEcef(g, &p, 1, &out).isOk());
  EXPECT_LT(distance(out, projDirect("EPSG:2154", p)), 1e-6);
  EXPECT_NEAR(ecefToGeodetic(out).height, 212.5, 1e-3);
  // --vertical-crs ellipsoidal says so explicitly, the same point.
  Georeference e;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:2154"), {"", "ellipsoidal"}, 870000, 6617000, 870100, 6617063,
                                  &e)
                  .isOk());
  EXPECT_EQ(e.verticalSource, "--vertical-crs");
  Vec3 same;
  ASSERT_TRUE(projectToEcef(e, &p, 1, &same).isOk());
  EXPECT_LT(distance(out, same), 1e-9);
}

TEST(Georeference, VerticalCrsOptionGivesAndReplacesTheVerticalDatum) {
  Georeference g;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:32632"), {"", "EPSG:5773"}, kW, kS, kE, kN, &g).isOk());
  EXPECT_EQ(g.vertical, "EPSG:5773 (EGM96 height)");
  EXPECT_EQ(g.verticalSource, "--vertical-crs");
  const Vec3 p{550000, 5305000, 100};
  Vec3 out;
  ASSERT_TRUE(projectToEcef(g, &p, 1, &out).isOk());
  EXPECT_LT(distance(out, projDirect("EPSG:32632+5773", p)), 1e-6);
  // On a compound CRS, "ellipsoidal" drops its vertical datum.
  Georeference e;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:32632+5773"), {"", "ellipsoidal"}, kW, kS, kE, kN, &e).isOk());
  ASSERT_TRUE(projectToEcef(e, &p, 1, &out).isOk());
  EXPECT_LT(distance(out, projDirect("EPSG:32632", p)), 1e-6);
  // --crs assigns a CRS to a DSM without one, or replaces the file's.
  Georeference c;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", "", {"EPSG:32632+5773", ""}, kW, kS, kE, kN, &c).isOk());
  EXPECT_EQ(c.vertical, "EPSG:5773 (EGM96 height)");
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:2154"), {"EPSG:32632", ""}, kW, kS, kE, kN, &c).isOk());
  EXPECT_EQ(c.horizontal, "EPSG:32632 (WGS 84 / UTM zone 32N)");
}

// A northing-first CRS (SWEREF99 TM's axes are N, E; GDAL's geotransform
// is always easting first): the adapter takes (E, N, H) all the same.
TEST(Georeference, AxisOrderIsEastingFirstWhateverTheCrs) {
  Georeference g;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:3006"), {}, 600000, 6600000, 610000, 6610000, &g).isOk());
  const Vec3 p{605000, 6605000, 10};
  Vec3 out;
  ASSERT_TRUE(projectToEcef(g, &p, 1, &out).isOk());
  const Geodetic geo = ecefToGeodetic(out);
  EXPECT_NEAR(geo.lonDeg, 16.8, 0.3);  // near Uppsala: 15 E is the central meridian, 600 km + 5 km east of it
  EXPECT_NEAR(geo.latDeg, 59.5, 0.3);
}

TEST(Georeference, RefusalsAreOneLineNamingTheFileOrOption) {
  Georeference g;
  Status s = resolveGeoreference("/d/dsm.tif", "", {}, 0, 0, 1, 1, &g);
  EXPECT_EQ(s.kind(), StatusKind::kBadInput);
  EXPECT_EQ(s.message(),
            "--dsm /d/dsm.tif: has no CRS; 3D Tiles need one (gdal_edit.py -a_srs EPSG:N /d/dsm.tif, or --crs EPSG:N)");
  struct Case {
    GeoOptions options;
    std::string start;
  };
  for (const Case& c : {Case{{"EPSG:999999", ""}, "--crs EPSG:999999: not a CRS PROJ knows"},
                        Case{{"nonsense", ""}, "--crs nonsense: not a CRS PROJ knows"},
                        Case{{"EPSG:4326", ""}, "--crs EPSG:4326: EPSG:4326 (WGS 84) is not a projected CRS"},
                        Case{{"", "EPSG:2154"}, "--vertical-crs EPSG:2154: not a vertical CRS"},
                        Case{{"", "EPSG:999999"}, "--vertical-crs EPSG:999999: not a CRS PROJ knows"},
                        Case{{"", "up"}, "--vertical-crs up: not a"}}) {
    SCOPED_TRACE(c.start);
    s = checkGeoOptions(c.options);
    EXPECT_EQ(s.kind(), StatusKind::kBadInput);
    EXPECT_EQ(s.message().rfind(c.start, 0), 0u) << s.message();
    EXPECT_EQ(s.message().find('\n'), std::string::npos);
    s = resolveGeoreference("/d/dsm.tif", wktOf("EPSG:32632"), c.options, kW, kS, kE, kN, &g);
    EXPECT_EQ(s.kind(), StatusKind::kBadInput);
    EXPECT_EQ(s.message().rfind(c.start, 0), 0u) << s.message();
  }
  EXPECT_TRUE(checkGeoOptions({"EPSG:2154+5720", "EPSG:5773"}).isOk());
  EXPECT_TRUE(checkGeoOptions({"", "ellipsoidal"}).isOk());
}

// NAP heights (the AHN sample's CRS) need the Dutch geoid grid, which
// Debian's proj-data lacks: refused, naming it, unless it is installed
// (PROJ_DATA), in which case the geoid is applied.
TEST(Georeference, MissingGeoidGridIsNamedWithHowToGetIt) {
  const double w = 120000, s = 480000, e = 121000, n = 481000;
  Georeference g;
  const Status st = resolveGeoreference("/d/ahn.tif", wktOf("EPSG:28992+5709"), {}, w, s, e, n, &g);
  if (!gridInstalled("nl_nsgi_nlgeo2018.tif")) {
    EXPECT_EQ(st.kind(), StatusKind::kBadInput);
    EXPECT_EQ(st.message(),
              "--dsm /d/ahn.tif: its heights (EPSG:5709 (NAP height)) need PROJ's grid nl_nsgi_nlgeo2018.tif, which is "
              "not installed (get it with projsync --file nl_nsgi_nlgeo2018.tif, or put it in a folder listed in "
              "PROJ_DATA)");
  } else {
    ASSERT_TRUE(st.isOk()) << st.message();
    const Vec3 p{120500, 480500, 0};
    Vec3 out;
    ASSERT_TRUE(projectToEcef(g, &p, 1, &out).isOk());
    EXPECT_LT(distance(out, projDirect("EPSG:28992+5709", p)), 1e-6);
    EXPECT_GT(ecefToGeodetic(out).height, 40);  // the geoid is about 43 m above the ellipsoid there
  }
  // The same for a --vertical-crs whose grid is missing (NGF-IGN69 needs IGN's RAF grids).
  const Status fr = resolveGeoreference("/d/bresse.tif", wktOf("EPSG:2154"), {"", "EPSG:5720"}, 870000, 6617000,
                                        870100, 6617063, &g);
  if (!gridInstalled("fr_ign_RAF18.tif") && !gridInstalled("fr_ign_RAF20.tif")) {
    EXPECT_EQ(fr.kind(), StatusKind::kBadInput);
    EXPECT_EQ(fr.message().rfind("--vertical-crs EPSG:5720: its heights (EPSG:5720 (NGF-IGN69 height)) need PROJ's "
                                 "grid fr_ign_RAF",
                                 0),
              0u)
        << fr.message();
  } else {
    EXPECT_TRUE(fr.isOk()) << fr.message();
  }
}

// Each thread keeps its own PROJ objects: the same points from four threads
// at once give the same answers.
TEST(Georeference, ProjectsFromSeveralThreadsAtOnce) {
  Georeference g;
  ASSERT_TRUE(resolveGeoreference("dsm.tif", wktOf("EPSG:32632+5773"), {}, kW, kS, kE, kN, &g).isOk());
  std::vector<Vec3> in(20000);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = {kW + 5.0 * double(i), kS + 0.5 * double(i), double(i % 300)};
  std::vector<Vec3> want(in.size());
  ASSERT_TRUE(projectToEcef(g, in.data(), in.size(), want.data()).isOk());
  std::vector<std::vector<Vec3>> got(4, std::vector<Vec3>(in.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round) (void)projectToEcef(g, in.data(), in.size(), got[t].data());
    });
  for (auto& t : threads) t.join();
  for (int t = 0; t < 4; ++t)
    for (std::size_t i = 0; i < in.size(); i += 997) EXPECT_EQ(got[t][i], want[i]) << t << " " << i;
}

}  // namespace
}  // namespace landmesh
