// Tests of the run evaluator on small hand-made output folders: a GeoTIFF DSM
// (and orthophoto), report.json, OBJ tiles written like landmesh's writer,
// and tiny JPEGs made with TurboJPEG.
#include "landmesh/eval/run_evaluator.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "../../src/eval/eval_inputs.hpp"
#include "../../src/eval/obj_reader.hpp"
#include "test_support.hpp"

namespace landmesh {
namespace {
namespace fs = std::filesystem;

// Raster: W x H pixels of 1 m, west edge 1000, south edge 2000.
constexpr int kW = 8, kH = 4;
constexpr double kWest = 1000.0, kSouth = 2000.0;

double plane(double x, double y) { return 10.0 + 0.1 * x + 0.05 * y; }

void writeDsm(const fs::path& path, int W, int H, const std::function<double(int col, int row)>& z,
              bool withNodata = false) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), W, H, 1, GDT_Float64, nullptr);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {kWest, 1.0, 0.0, kSouth + H, 0.0, -1.0};
  ds->SetGeoTransform(gt);
  std::vector<double> buf(static_cast<size_t>(W * H));
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) buf[static_cast<size_t>(r * W + c)] = z(c, r);
  if (withNodata) ds->GetRasterBand(1)->SetNoDataValue(-9999.0);
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, W, H, buf.data(), W, H, GDT_Float64, 0, 0, nullptr),
            CE_None);
  GDALClose(ds);
}

std::array<uint8_t, 3> orthoColour(int col, int row) {
  return {static_cast<uint8_t>(40 + 20 * col), static_cast<uint8_t>(60 + 15 * row), 120};
}

// The orthophoto over the DSM's extent with `k` x `k` ortho pixels per DSM
// pixel, each of the colour of the DSM pixel it lies in.
void writeOrtho(const fs::path& path, int k = 1) {
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  const int w = kW * k, h = kH * k;
  GDALDataset* ds = drv->Create(path.c_str(), w, h, 3, GDT_Byte, nullptr);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {kWest, 1.0 / k, 0.0, kSouth + kH, 0.0, -1.0 / k};
  ds->SetGeoTransform(gt);
  for (int b = 0; b < 3; ++b) {
    std::vector<uint8_t> plane(static_cast<size_t>(w * h));
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) plane[static_cast<size_t>(r * w + c)] = orthoColour(c / k, r / k)[static_cast<size_t>(b)];
    ASSERT_EQ(ds->GetRasterBand(b + 1)->RasterIO(GF_Write, 0, 0, w, h, plane.data(), w, h, GDT_Byte, 0, 0, nullptr),
              CE_None);
  }
  GDALClose(ds);
}

// A tile's colour: the ortho's columns [c0, c0 + 4), all rows, as a JPEG.
void writeTileJpeg(const fs::path& path, int c0, bool invert) {
  const int w = 4, h = kH;
  std::vector<unsigned char> rgb(static_cast<size_t>(w * h * 3));
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      for (int k = 0; k < 3; ++k) {
        uint8_t v = orthoColour(c0 + c, r)[static_cast<size_t>(k)];
        rgb[static_cast<size_t>((r * w + c) * 3 + k)] = invert ? static_cast<uint8_t>(255 - v) : v;
      }
  tjhandle tj = tjInitCompress();
  unsigned char* jpeg = nullptr;
  unsigned long size = 0;
  ASSERT_EQ(tjCompress2(tj, rgb.data(), w, 0, h, TJPF_RGB, &jpeg, &size, TJSAMP_444, 95, TJFLAG_ACCURATEDCT), 0);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(jpeg), static_cast<std::streamsize>(size));
  tjFree(jpeg);
  tjDestroy(tj);
}

void writeReport(const fs::path& dir, int64_t Cs, int64_t Nw, int64_t Nh, int64_t Ws = kW, int64_t Hs = kH,
                 int64_t sampling = 1) {
  nlohmann::json j;
  j["version"] = "test";
  j["origin"] = {kWest, kSouth, 0.0};
  j["plan"] = {{"Cs", Cs}, {"Ws", Ws}, {"Hs", Hs}, {"Nw", Nw}, {"Nh", Nh}};
  j["options"] = {{"tile_size", Cs}, {"overlap", 1}, {"sampling", sampling}};
  std::ofstream(dir / "report.json") << j.dump(2);
}

// An OBJ mesh as the writer would emit it.
struct TestMesh {
  std::vector<Vec3> v;
  std::vector<std::array<double, 2>> vt;  // empty: untextured
  std::vector<std::array<int, 3>> f;      // 0-based

  int vertexAt(double x, double y) const {
    for (size_t k = 0; k < v.size(); ++k)
      if (v[k].x == x && v[k].y == y) return static_cast<int>(k);
    return -1;
  }
  // Removes the triangles made of exactly these three vertices (any order).
  void removeTriangle(int a, int b, int c) {
    std::erase_if(f, [&](const std::array<int, 3>& t) {
      std::array<int, 3> s = t, q = {a, b, c};
      std::sort(s.begin(), s.end());
      std::sort(q.begin(), q.end());
      return s == q;
    });
  }
};

// Grid tile over vertex columns `xs` (west to east) and rows `ys` (north to
// south), z = zf(x, y), each cell split SW-NE, counter-clockwise. With
// `uvX0 >= 0`, vt = ((x - uvX0) / 4, y / kH).
TestMesh gridTile(const std::vector<double>& xs, const std::vector<double>& ys,
                  const std::function<double(double, double)>& zf, double uvX0 = -1) {
  TestMesh m;
  for (double y : ys)
    for (double x : xs) {
      m.v.push_back({x, y, zf(x, y)});
      if (uvX0 >= 0) m.vt.push_back({(x - uvX0) / 4.0, y / kH});
    }
  const int nx = static_cast<int>(xs.size());
  for (int r = 0; r + 1 < static_cast<int>(ys.size()); ++r)
    for (int i = 0; i + 1 < nx; ++i) {
      int d = r * nx + i, c = d + 1, a = d + nx, b = a + 1;  // d NW, c NE, a SW, b SE
      m.f.push_back({a, b, c});
      m.f.push_back({a, c, d});
    }
  return m;
}

void writeObj(const fs::path& path, const TestMesh& m, bool withMtl) {
  std::string name = path.stem().string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fprintf(f, "# landmesh test tile\n# origin %.6f %.6f 0.000000\n", kWest, kSouth);
  if (withMtl) std::fprintf(f, "mtllib %s.mtl\nusemtl tile\n", name.c_str());
  for (const auto& p : m.v) std::fprintf(f, "v %.6f %.6f %.6f\n", p.x, p.y, p.z);
  for (const auto& t : m.vt) std::fprintf(f, "vt %.6f %.6f\n", t[0], t[1]);
  for (const auto& t : m.f) {
    if (m.vt.empty())
      std::fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    else
      std::fprintf(f, "f %d/%d %d/%d %d/%d\n", t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1, t[2] + 1, t[2] + 1);
  }
  std::fclose(f);
  if (withMtl) std::ofstream(path.parent_path() / (name + ".mtl")) << "newmtl tile\nKd 1 1 1\nmap_Kd " << name << ".jpg\n";
}

const std::vector<double> kWestXs = {0.5, 1.5, 2.5, 3.5, 4.0};
const std::vector<double> kEastXs = {4.0, 4.5, 5.5, 6.5, 7.5};
const std::vector<double> kYs = {3.5, 2.5, 1.5, 0.5};

// A two-tile run (1 row, 2 columns, Cs = 4) over an 8 x 4 plane DSM.
struct TwoTileRun {
  fs::path dir;
  TestMesh west, east;
  EvalOptions options;

  explicit TwoTileRun(const std::string& name, double offset = 0.0, bool textured = false) {
    dir = test::tempDir(name);
    fs::create_directories(dir / "tiles");
    writeDsm(dir / "dsm.tif", kW, kH, [](int c, int r) { return plane(c + 0.5, kH - r - 0.5); });
    writeReport(dir, 4, 2, 1);
    auto zf = [offset](double x, double y) { return plane(x, y) + offset; };
    west = gridTile(kWestXs, kYs, zf, textured ? 0.0 : -1.0);
    east = gridTile(kEastXs, kYs, zf, textured ? 4.0 : -1.0);
    options.outDir = dir.string();
    options.dsmPath = (dir / "dsm.tif").string();
  }
  void write(bool withMtl = false) {
    writeObj(dir / "tiles" / "0_0.obj", west, withMtl);
    writeObj(dir / "tiles" / "0_1.obj", east, withMtl);
  }
  EvalReport evaluate() {
    EvalReport rep;
    Status st = evaluateRun(options, &rep);
    EXPECT_TRUE(st.isOk()) << st.message();
    return rep;
  }
};

TEST(RunEvaluator, TwoTilesSharingIdenticalSeamVerticesAreWatertightAndCoverOnce) {
  TwoTileRun run("eval_seam_ok");
  run.write();
  EvalReport r = run.evaluate();
  EXPECT_EQ(r.tiles, 2);
  EXPECT_EQ(r.missingTiles, 0);
  EXPECT_EQ(r.vertices, 5 * 4 * 2 - 4);  // the 4 seam vertices welded
  EXPECT_EQ(r.triangles, 2 * 2 * 4 * 3);
  EXPECT_EQ(r.cracks, 0);
  EXPECT_EQ(r.boundaryEdges, 8 + 8 + 3 + 3);  // the hull: south, north, west, east
  EXPECT_EQ(r.nonManifoldEdges, 0);
  EXPECT_EQ(r.misorientedEdges, 0);
  EXPECT_EQ(r.flipped, 0);
  EXPECT_EQ(r.degenerate, 0);
  EXPECT_EQ(r.tJunctions, 0);
  EXPECT_EQ(r.nodataTouching, 0);
  EXPECT_EQ(r.validPixels, kW * kH);
  EXPECT_EQ(r.interiorPixels, (kW - 2) * (kH - 2));
  EXPECT_EQ(r.coveredOnce, r.interiorPixels);
  EXPECT_EQ(r.uncovered, 0);
  EXPECT_EQ(r.coveredTwice, 0);
  EXPECT_EQ(r.overlapOther, 0);
  EXPECT_EQ(r.errorSamples, kW * kH);  // hull pixels too: the shift goes inwards
  EXPECT_LT(r.maxError, 1e-5);         // 6 decimals in the OBJ
  EXPECT_EQ(r.textureSamples, 0);
  EXPECT_TRUE(std::isnan(r.textureMeanAbs));
  nlohmann::json j = r.toJson();
  EXPECT_EQ(j["cracks"], 0);
  EXPECT_TRUE(j["texture_mean_abs"].is_null());
}

TEST(RunEvaluator, SeamVertexNudgedByOneMillimetreGivesCracks) {
  TwoTileRun run("eval_seam_nudged");
  int k = run.east.vertexAt(4.0, 1.5);
  ASSERT_GE(k, 0);
  run.east.v[static_cast<size_t>(k)].y += 0.001;
  run.write();
  EvalReport r = run.evaluate();
  EXPECT_GT(r.cracks, 0);
  EXPECT_EQ(r.vertices, 5 * 4 * 2 - 3);
  EXPECT_EQ(r.flipped, 0);
}

TEST(RunEvaluator, FlippedTriangleIsCounted) {
  TwoTileRun run("eval_flipped");
  std::swap(run.west.f[3][1], run.west.f[3][2]);
  run.write();
  EvalReport r = run.evaluate();
  EXPECT_EQ(r.flipped, 1);
  EXPECT_GT(r.misorientedEdges, 0);
  EXPECT_EQ(r.cracks, 0);
}

TEST(RunEvaluator, NodataPixelUnderTrianglesIsCountedAndItsRimIsNoCrack) {
  // Invalid pixel at column 2, row 1 (centre x 2.5, y 2.5).
  TwoTileRun run("eval_nodata");
  writeDsm(run.dir / "dsm.tif", kW, kH,
           [](int c, int r) { return c == 2 && r == 1 ? -9999.0 : plane(c + 0.5, kH - r - 0.5); }, true);
  const int v = run.west.vertexAt(2.5, 2.5);
  ASSERT_GE(v, 0);
  int incident = 0;
  for (const auto& t : run.west.f) incident += (t[0] == v || t[1] == v || t[2] == v) ? 1 : 0;
  run.write();
  EvalReport full = run.evaluate();
  EXPECT_EQ(full.nodataTouching, incident);
  EXPECT_EQ(full.validPixels, kW * kH - 1);

  // A mesh that leaves the hole out: nothing touches nodata, the rim is no crack.
  std::erase_if(run.west.f, [v](const std::array<int, 3>& t) { return t[0] == v || t[1] == v || t[2] == v; });
  run.write();
  EvalReport holed = run.evaluate();
  EXPECT_EQ(holed.nodataTouching, 0);
  EXPECT_EQ(holed.cracks, 0);
  EXPECT_GT(holed.boundaryEdges, full.boundaryEdges);
  EXPECT_EQ(holed.uncovered, 0);  // the hole's neighbours are not interior pixels

  // A pixel left out with valid data is a crack rim and an uncovered pixel.
  writeDsm(run.dir / "dsm.tif", kW, kH, [](int c, int r) { return plane(c + 0.5, kH - r - 0.5); }, true);
  EvalReport gap = run.evaluate();
  EXPECT_GT(gap.cracks, 0);
  EXPECT_GT(gap.uncovered, 0);
}

TEST(RunEvaluator, InvalidPixelCentreInsideALargeTriangleTouchesNodata) {
  TwoTileRun run("eval_nodata_inside");
  writeDsm(run.dir / "dsm.tif", kW, kH,
           [](int c, int r) { return c == 1 && r == 1 ? -9999.0 : plane(c + 0.5, kH - r - 0.5); }, true);
  // West tile as two big triangles over its whole extent.
  TestMesh big = gridTile({0.5, 4.0}, {3.5, 0.5}, plane);
  run.west = big;
  run.write();
  EvalReport r = run.evaluate();
  EXPECT_EQ(r.nodataTouching, 1);  // (1.5, 2.5) lies inside the upper-left triangle only
}

TEST(RunEvaluator, VerticalErrorIsExactOnATiltedPlane) {
  TwoTileRun run("eval_error", 0.25);
  run.write();
  EvalReport r = run.evaluate();
  EXPECT_EQ(r.errorSamples, kW * kH);
  EXPECT_NEAR(r.rmse, 0.25, 2e-6);
  EXPECT_NEAR(r.maxError, 0.25, 2e-6);
  EXPECT_NEAR(r.rmseSeam, 0.25, 2e-6);
  EXPECT_NEAR(r.maxErrorSeam, 0.25, 2e-6);
  EXPECT_NEAR(r.rmseInterior, 0.25, 2e-6);
  EXPECT_NEAR(r.maxErrorInterior, 0.25, 2e-6);
  EXPECT_EQ(r.cracks, 0);
}

TEST(RunEvaluator, SeamBandSplitsTheError) {
  // The DSM differs from the plane mesh by 1 m in columns 0 and 7 only, out of
  // the seam band (core boundary at column 4, band 2: columns 2..5 are seam).
  TwoTileRun run("eval_seam_band");
  writeDsm(run.dir / "dsm.tif", kW, kH,
           [](int c, int r) { return plane(c + 0.5, kH - r - 0.5) + ((c == 0 || c == 7) ? 1.0 : 0.0); });
  run.write();
  EvalReport r = run.evaluate();
  EXPECT_LT(r.maxErrorSeam, 1e-5);
  EXPECT_NEAR(r.maxErrorInterior, 1.0, 1e-5);
  EXPECT_NEAR(r.rmseInterior, std::sqrt(8.0 / 16.0), 1e-5);  // 8 of 16 interior-band samples are off by 1
  EXPECT_NEAR(r.rmse, std::sqrt(8.0 / 32.0), 1e-5);
}

TEST(RunEvaluator, TJunctionOnTheSeamIsDetected) {
  TwoTileRun run("eval_tjunction");
  TestMesh& e = run.east;
  const int a = e.vertexAt(4.0, 1.5), b = e.vertexAt(4.5, 1.5), c = e.vertexAt(4.5, 2.5), d = e.vertexAt(4.0, 2.5);
  ASSERT_TRUE(a >= 0 && b >= 0 && c >= 0 && d >= 0);
  e.removeTriangle(a, b, c);
  e.removeTriangle(a, c, d);
  const int m = static_cast<int>(e.v.size());
  e.v.push_back({4.0, 2.0, plane(4.0, 2.0)});
  e.f.push_back({a, b, m});
  e.f.push_back({m, b, c});
  e.f.push_back({m, c, d});
  run.write();
  EvalReport r = run.evaluate();
  EXPECT_EQ(r.tJunctions, 1);
  EXPECT_EQ(r.cracks, 3);  // the west edge a-d and the east edges a-m, m-d
  EXPECT_EQ(r.flipped, 0);
  EXPECT_EQ(r.overlapOther, 0);
}

TEST(RunEvaluator, TextureErrorIsSmallForTheOrthoAndLargeForAWrongImage) {
  TwoTileRun run("eval_texture", 0.0, true);
  writeOrtho(run.dir / "ortho.tif");
  run.options.orthoPath = (run.dir / "ortho.tif").string();
  run.write(/*withMtl=*/true);
  writeTileJpeg(run.dir / "tiles" / "0_0.jpg", 0, false);
  writeTileJpeg(run.dir / "tiles" / "0_1.jpg", 4, false);
  EvalReport good = run.evaluate();
  EXPECT_EQ(good.texturedTiles, 2);
  EXPECT_EQ(good.textureSamples, kW * kH);
  EXPECT_LT(good.textureMeanAbs, 2.0);
  EXPECT_LT(good.textureWorstTileMeanAbs, 3.0);

  writeTileJpeg(run.dir / "tiles" / "0_1.jpg", 4, true);
  EvalReport bad = run.evaluate();
  EXPECT_GT(bad.textureWorstTileMeanAbs, 40.0);
  EXPECT_GT(bad.textureMeanAbs, 20.0);
  EXPECT_LT(bad.textureMeanAbs, bad.textureWorstTileMeanAbs);
}

TEST(RunEvaluator, TextureIsComparedThroughBothGeotransformsWhenTheOrthoGridDiffers) {
  TwoTileRun run("eval_texture_grid", 0.0, true);
  writeOrtho(run.dir / "ortho.tif", 2);  // 0.5 m ortho pixels
  run.options.orthoPath = (run.dir / "ortho.tif").string();
  run.write(/*withMtl=*/true);
  writeTileJpeg(run.dir / "tiles" / "0_0.jpg", 0, false);
  writeTileJpeg(run.dir / "tiles" / "0_1.jpg", 4, false);
  EvalReport r = run.evaluate();
  EXPECT_EQ(r.textureSamples, kW * kH);
  EXPECT_LT(r.textureMeanAbs, 2.0);
}

TEST(RunEvaluator, MissingReportJsonIsBadInputNamingTheFile) {
  TwoTileRun run("eval_no_report");
  run.write();
  fs::remove(run.dir / "report.json");
  EvalReport r;
  Status st = evaluateRun(run.options, &r);
  EXPECT_EQ(st.kind(), StatusKind::kBadInput);
  EXPECT_NE(st.message().find((run.dir / "report.json").string()), std::string::npos) << st.message();
}

TEST(RunEvaluator, BrokenInputsAreBadInputNamingTheFile) {
  TwoTileRun run("eval_broken");
  run.write();
  EvalReport r;
  {
    EvalOptions o = run.options;
    o.dsmPath = (run.dir / "nope.tif").string();
    Status st = evaluateRun(o, &r);
    EXPECT_EQ(st.kind(), StatusKind::kBadInput);
    EXPECT_NE(st.message().find("nope.tif"), std::string::npos) << st.message();
  }
  {
    std::ofstream(run.dir / "tiles" / "0_1.obj", std::ios::app) << "f 1 2 999\n";
    Status st = evaluateRun(run.options, &r);
    EXPECT_EQ(st.kind(), StatusKind::kBadInput);
    EXPECT_NE(st.message().find("0_1.obj"), std::string::npos) << st.message();
  }
  {
    run.write(/*withMtl=*/true);  // names 0_0.jpg, which does not exist
    Status st = evaluateRun(run.options, &r);
    EXPECT_EQ(st.kind(), StatusKind::kBadInput);
    EXPECT_NE(st.message().find("0_0.jpg"), std::string::npos) << st.message();
  }
  {
    run.write();
    EvalOptions o = run.options;
    o.sampling = 2;
    Status st = evaluateRun(o, &r);
    EXPECT_EQ(st.kind(), StatusKind::kBadInput);
    EXPECT_NE(st.message().find("report.json"), std::string::npos) << st.message();
  }
}

TEST(RunEvaluator, MissingTileOfThePlanIsCountedAndLeavesPixelsUncovered) {
  TwoTileRun run("eval_missing_tile");
  run.write();
  fs::remove(run.dir / "tiles" / "0_1.obj");
  EvalReport r = run.evaluate();
  EXPECT_EQ(r.tiles, 1);
  EXPECT_EQ(r.missingTiles, 1);
  EXPECT_GT(r.uncovered, 0);
  EXPECT_EQ(r.cracks, 3);  // the west tile's seam edges
}

TEST(RunEvaluator, SampledGridWithClippedLastColumnIsTheReference) {
  // 7 x 8 pixels at s = 2: sampled 4 x 4 (last column block [6, 7), centre
  // x = 6.5), Cs = 2, 2 x 2 tiles cut at x = 4 and y = 4.
  fs::path dir = test::tempDir("eval_sampled_run");
  fs::create_directories(dir / "tiles");
  const int W = 7, H = 8;
  writeDsm(dir / "dsm.tif", W, H, [](int c, int r) { return plane(c + 0.5, H - r - 0.5); });
  writeReport(dir, 2, 2, 2, 4, 4, 2);
  const std::vector<std::vector<double>> xs = {{1, 3, 4}, {4, 5, 6.5}};
  const std::vector<std::vector<double>> ys = {{7, 5, 4}, {4, 3, 1}};
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c)
      writeObj(dir / "tiles" / (std::to_string(r) + "_" + std::to_string(c) + ".obj"),
               gridTile(xs[static_cast<size_t>(c)], ys[static_cast<size_t>(r)], plane), false);
  EvalOptions o;
  o.outDir = dir.string();
  o.dsmPath = (dir / "dsm.tif").string();
  EvalReport rep;
  Status st = evaluateRun(o, &rep);
  ASSERT_TRUE(st.isOk()) << st.message();
  EXPECT_EQ(rep.tiles, 4);
  EXPECT_EQ(rep.cracks, 0);
  EXPECT_EQ(rep.tJunctions, 0);
  EXPECT_EQ(rep.boundaryEdges, 4 * 4);
  EXPECT_EQ(rep.validPixels, 16);
  EXPECT_EQ(rep.interiorPixels, 4);
  EXPECT_EQ(rep.coveredOnce, 4);
  EXPECT_EQ(rep.overlapOther, 0);
  EXPECT_EQ(rep.errorSamples, 16);
  EXPECT_LT(rep.maxError, 1e-5);  // the block mean of a plane is the plane at the block centre

  // The same folder judged at the wrong sampling is refused.
  o.sampling = 1;
  EXPECT_EQ(evaluateRun(o, &rep).kind(), StatusKind::kBadInput);
}

TEST(EvalObjReader, AcceptsTheUsualFaceFormsAndFanTriangulates) {
  eval::ObjMesh m;
  const std::string text =
      "# origin 1.5 2.5 0\nmtllib a b.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 +0.5\nv 0 1 -0\nvt 0 0\nvt 1 0\nvt 1 1\n"
      "usemtl x\nf 1/1 2/2 3/3\nf 1//1 3//1 4//1\nf -4 -3 -2 -1\r\n\n  f 1 2 3   \n";
  ASSERT_TRUE(eval::parseObj(text, "t.obj", &m).isOk());
  ASSERT_EQ(m.positions.size(), 4u);
  EXPECT_EQ(m.positions[2].z, 0.5);
  EXPECT_FALSE(std::signbit(m.positions[3].z));
  ASSERT_EQ(m.faces.size(), 5u);
  EXPECT_TRUE(m.faces[0].hasUv());
  EXPECT_EQ(m.faces[0].vt[2], 2);
  EXPECT_FALSE(m.faces[1].hasUv());
  EXPECT_EQ(m.faces[1].v[2], 3u);
  EXPECT_EQ(m.faces[3].v[0], 0u);  // the quad fans from its first corner
  EXPECT_EQ(m.faces[3].v[1], 2u);
  EXPECT_EQ(m.faces[3].v[2], 3u);
  EXPECT_EQ(m.mtllib, "a b.mtl");
  ASSERT_TRUE(m.origin.has_value());
  EXPECT_EQ((*m.origin)[1], 2.5);
}

TEST(EvalObjReader, MalformedLinesNameFileAndLine) {
  eval::ObjMesh m;
  Status st = eval::parseObj("v 0 0 0\nv 1 0 x\n", "t.obj", &m);
  EXPECT_EQ(st.kind(), StatusKind::kBadInput);
  EXPECT_NE(st.message().find("t.obj:2"), std::string::npos) << st.message();
  st = eval::parseObj("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "t.obj", &m);
  EXPECT_NE(st.message().find("t.obj:3"), std::string::npos) << st.message();
  st = eval::parseObj("v 0 0 0\nf 1 1\n", "t.obj", &m);
  EXPECT_EQ(st.kind(), StatusKind::kBadInput);
}

TEST(EvalInputs, SampledDsmIsTheMeanOfValidPixelsOfClippedBlocks) {
  fs::path dir = test::tempDir("eval_sampled_dsm");
  // 5 x 3 pixels, s = 2: sampled 3 x 2, the last column and row are clipped.
  writeDsm(dir / "dsm.tif", 5, 3, [](int c, int r) { return (c == 1 && r == 0) ? -9999.0 : 10.0 * r + c; }, true);
  eval::SampledDsm d;
  ASSERT_TRUE(eval::readSampledDsm((dir / "dsm.tif").string(), 2, &d).isOk());
  ASSERT_EQ(d.Ws, 3);
  ASSERT_EQ(d.Hs, 2);
  EXPECT_DOUBLE_EQ(d.at(0, 0), (0.0 + 10.0 + 11.0) / 3.0);  // (1, 0) is nodata
  EXPECT_DOUBLE_EQ(d.at(2, 0), (4.0 + 14.0) / 2.0);
  EXPECT_DOUBLE_EQ(d.at(2, 1), 24.0);
  EXPECT_DOUBLE_EQ(d.xs[2], 4.5);  // centre of the clipped block [4, 5)
  EXPECT_DOUBLE_EQ(d.ys[0], 2.0);  // rows [0, 2) of 3: y from 3 down to 1
  EXPECT_DOUBLE_EQ(d.ys[1], 0.5);
  writeDsm(dir / "dsm.tif", 2, 2, [](int, int) { return -9999.0; }, true);
  ASSERT_TRUE(eval::readSampledDsm((dir / "dsm.tif").string(), 2, &d).isOk());
  EXPECT_FALSE(d.valid(0, 0));
}

}  // namespace
}  // namespace landmesh
