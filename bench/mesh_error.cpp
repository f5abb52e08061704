// Helpers for comparing landmesh with a reference mesher (hmm, greedy
// insertion) on the same raster; the benchmark's only dependency is GDAL.
//
//   mesh_error png --dsm DSM --out HEIGHTS.png
//       Writes the DSM as a 16-bit greyscale PNG (what hmm reads): grey
//       0..65535 spans [zmin, zmax] of the valid heights; nodata pixels take
//       the heights interpolated along their row (so the reference spends no
//       triangles on walls into holes; they are not measured). Prints one
//       JSON line: zmin, zmax, pixel (metres), and zscale = (zmax - zmin) /
//       pixel, hmm's -z (heights in pixel widths).
//   mesh_error error --dsm DSM (--stl MESH.stl --zmin A --pixel P | --landmesh-out DIR)
//       Measures a mesh's vertical error at every valid pixel centre of the
//       DSM: a binary STL in hmm's frame (x = column, y = (height-1) - row,
//       z in pixel widths above zmin), or the OBJ tiles of a landmesh output
//       folder (the README's coordinate contract). Prints one JSON line:
//       triangles, rmse and max (metres), samples (valid pixels covered) and
//       uncovered (valid pixels under no triangle).
// Exit 0 done, 2 bad usage or unreadable input.
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Dsm {
  int w = 0, h = 0;
  double pixel = 1;
  std::vector<float> z;  // NaN where nodata
};

bool readDsm(const std::string& path, Dsm* d) {
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY);
  if (!ds) return false;
  d->w = ds->GetRasterXSize();
  d->h = ds->GetRasterYSize();
  double gt[6];
  ds->GetGeoTransform(gt);
  d->pixel = gt[1];
  GDALRasterBand* b = ds->GetRasterBand(1);
  int has = 0;
  const double nd = b->GetNoDataValue(&has);
  d->z.resize(size_t(d->w) * d->h);
  const bool ok = b->RasterIO(GF_Read, 0, 0, d->w, d->h, d->z.data(), d->w, d->h, GDT_Float32, 0, 0, nullptr) == CE_None;
  GDALClose(ds);
  for (float& v : d->z)
    if (!std::isfinite(v) || (has && v == float(nd)) || std::fabs(v) > 1e5) v = NAN;
  return ok;
}

int writePng(const Dsm& d, const std::string& out) {
  float lo = INFINITY, hi = -INFINITY;
  for (float v : d.z)
    if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi)) return std::fprintf(stderr, "mesh_error: no valid height\n"), 2;
  const double range = std::max(1e-6, double(hi) - lo);
  std::vector<uint16_t> g(d.z.size());
  for (int y = 0; y < d.h; ++y) {
    const float* row = &d.z[size_t(y) * d.w];
    int prev = -1;  // last valid column
    for (int x = 0; x <= d.w; ++x) {
      if (x < d.w && std::isnan(row[x])) continue;
      // Fill the gap (prev, x) from its valid ends.
      for (int k = prev + 1; k < x; ++k) {
        double v = lo;
        if (prev >= 0 && x < d.w) v = row[prev] + (row[x] - row[prev]) * double(k - prev) / (x - prev);
        else if (prev >= 0) v = row[prev];
        else if (x < d.w) v = row[x];
        g[size_t(y) * d.w + k] = uint16_t(std::lround((v - lo) / range * 65535.0));
      }
      if (x < d.w) g[size_t(y) * d.w + x] = uint16_t(std::lround((row[x] - lo) / range * 65535.0));
      prev = x;
    }
  }
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDataset* m = mem->Create("", d.w, d.h, 1, GDT_UInt16, nullptr);
  bool ok = m->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, d.w, d.h, g.data(), d.w, d.h, GDT_UInt16, 0, 0, nullptr) == CE_None;
  GDALDataset* png = GetGDALDriverManager()->GetDriverByName("PNG")->CreateCopy(out.c_str(), m, FALSE, nullptr, nullptr, nullptr);
  ok = ok && png != nullptr;
  if (png) GDALClose(png);
  GDALClose(m);
  std::filesystem::remove(out + ".aux.xml");
  if (!ok) return std::fprintf(stderr, "mesh_error: cannot write %s\n", out.c_str()), 1;
  std::printf("{\"zmin\":%.6f,\"zmax\":%.6f,\"pixel\":%.6f,\"zscale\":%.6f}\n", lo, hi, d.pixel, range / d.pixel);
  return 0;
}

// Vertices in pixel-index space: (column, row) of pixel centres, z in metres.
struct P {
  double c, r, z;
};

struct Measure {
  const Dsm& d;
  std::vector<uint8_t> covered;
  double sum2 = 0, max = 0;
  int64_t samples = 0, triangles = 0;
  explicit Measure(const Dsm& dsm) : d(dsm), covered(dsm.z.size(), 0) {}

  void triangle(const P& a, const P& b, const P& c) {
    ++triangles;
    const double det = (b.c - a.c) * (c.r - a.r) - (c.c - a.c) * (b.r - a.r);
    if (std::fabs(det) < 1e-12) return;
    const int c0 = std::max(0, int(std::ceil(std::min({a.c, b.c, c.c}) - 1e-9)));
    const int c1 = std::min(d.w - 1, int(std::floor(std::max({a.c, b.c, c.c}) + 1e-9)));
    const int r0 = std::max(0, int(std::ceil(std::min({a.r, b.r, c.r}) - 1e-9)));
    const int r1 = std::min(d.h - 1, int(std::floor(std::max({a.r, b.r, c.r}) + 1e-9)));
    for (int r = r0; r <= r1; ++r)
      for (int col = c0; col <= c1; ++col) {
        const double l1 = ((col - a.c) * (c.r - a.r) - (c.c - a.c) * (r - a.r)) / det;
        const double l2 = ((b.c - a.c) * (r - a.r) - (col - a.c) * (b.r - a.r)) / det;
        const double l0 = 1 - l1 - l2;
        if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
        const size_t k = size_t(r) * d.w + col;
        if (covered[k]) continue;  // a pixel on a shared edge counts once
        covered[k] = 1;
        const float z = d.z[k];
        if (std::isnan(z)) continue;
        const double e = std::fabs(l0 * a.z + l1 * b.z + l2 * c.z - z);
        sum2 += e * e, max = std::max(max, e), ++samples;
      }
  }

  int report() const {
    int64_t uncovered = 0;
    for (size_t k = 0; k < d.z.size(); ++k) uncovered += !covered[k] && !std::isnan(d.z[k]);
    std::printf("{\"triangles\":%lld,\"rmse\":%.6f,\"max\":%.6f,\"samples\":%lld,\"uncovered\":%lld}\n",
                (long long)triangles, samples ? std::sqrt(sum2 / samples) : 0.0, max, (long long)samples,
                (long long)uncovered);
    return 0;
  }
};

int measureStl(const Dsm& d, const std::string& path, double zmin, double pixel) {
  std::ifstream f(path, std::ios::binary);
  char header[80];
  uint32_t n = 0;
  if (!f.read(header, 80) || !f.read(reinterpret_cast<char*>(&n), 4))
    return std::fprintf(stderr, "mesh_error: %s: not a binary STL\n", path.c_str()), 2;
  Measure m(d);
  char rec[50];
  for (uint32_t t = 0; t < n; ++t) {
    if (!f.read(rec, 50)) return std::fprintf(stderr, "mesh_error: %s: truncated\n", path.c_str()), 2;
    float v[9];
    std::memcpy(v, rec + 12, 36);
    P p[3];
    for (int k = 0; k < 3; ++k) p[k] = {v[3 * k], (d.h - 1) - double(v[3 * k + 1]), v[3 * k + 2] * pixel + zmin};
    m.triangle(p[0], p[1], p[2]);
  }
  return m.report();
}

int measureLandmesh(const Dsm& d, const std::string& dir) {
  Measure m(d);
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(dir) / "tiles", ec)) {
    if (e.path().extension() != ".obj") continue;
    std::ifstream f(e.path());
    std::vector<P> vs;
    std::string line;
    while (std::getline(f, line)) {
      if (line.rfind("v ", 0) == 0) {
        double x, y, z;
        std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z);
        vs.push_back({x / d.pixel - 0.5, d.h - 0.5 - y / d.pixel, z});
      } else if (line.rfind("f ", 0) == 0) {
        std::istringstream s(line.substr(2));
        std::string tok;
        int idx[3], k = 0;
        while (k < 3 && s >> tok) idx[k++] = std::atoi(tok.c_str()) - 1;
        if (k == 3) m.triangle(vs[idx[0]], vs[idx[1]], vs[idx[2]]);
      }
    }
  }
  if (ec) return std::fprintf(stderr, "mesh_error: %s/tiles: %s\n", dir.c_str(), ec.message().c_str()), 2;
  return m.report();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "mesh_error: png|error ...\n"), 2;
  const std::string mode = argv[1];
  std::string dsm, out, stl, landmeshOut;
  double zmin = NAN, pixel = NAN;
  for (int a = 2; a + 1 < argc; a += 2) {
    const std::string k = argv[a], v = argv[a + 1];
    if (k == "--dsm") dsm = v;
    else if (k == "--out") out = v;
    else if (k == "--stl") stl = v;
    else if (k == "--zmin") zmin = std::atof(v.c_str());
    else if (k == "--pixel") pixel = std::atof(v.c_str());
    else if (k == "--landmesh-out") landmeshOut = v;
    else return std::fprintf(stderr, "mesh_error: unknown option %s\n", k.c_str()), 2;
  }
  GDALAllRegister();
  Dsm d;
  if (dsm.empty() || !readDsm(dsm, &d)) return std::fprintf(stderr, "mesh_error: cannot read --dsm %s\n", dsm.c_str()), 2;
  if (mode == "png" && !out.empty()) return writePng(d, out);
  if (mode == "error" && !stl.empty() && std::isfinite(zmin) && std::isfinite(pixel)) return measureStl(d, stl, zmin, pixel);
  if (mode == "error" && !landmeshOut.empty()) return measureLandmesh(d, landmeshOut);
  return std::fprintf(stderr, "mesh_error: bad usage (see the file comment)\n"), 2;
}
