// Builds a large real-surface benchmark input from a small real DSM: the
// source mirror-tiled (every other copy flipped, so heights stay continuous
// across copies) to WIDTH x HEIGHT pixels, written the way surveys are
// delivered:
//
//   OUT/dsm.tif, OUT/ortho.tif   one GeoTIFF each, tiled 512 x 512; the DSM
//                                Float32 DEFLATE with the floating-point
//                                predictor, the orthophoto JPEG in YCbCr
//   OUT/tiles/{dsm,ortho}_R_C.tif 2000 x 2000 pixel tiles (IGN LiDAR HD's
//                                1 km at 0.5 m), tiled 256 x 256, same codecs
//   OUT/dsm.vrt, OUT/ortho.vrt   the VRT mosaics of those tiles
//
// The orthophoto is the source's own RGB image mirrored the same way
// (--ortho), or, for a DSM that has none, one synthesised from the surface
// (--ortho-from-surface): ground, low vegetation, trees and roofs coloured by
// height above the local ground and roughness, shaded by a north-west sun,
// water (nodata) dark. It is a plausible image, not a photograph.
//
// Georeferencing: the source's CRS, pixel size and north-west corner; the
// mosaic extends east and south. Heights and nodata are the source's.
//
// Usage: make_real_mosaic --dsm SRC.tif (--ortho SRC_RGB.tif | --ortho-from-surface)
//                         --width W --height H --out DIR [--vrt-tile 2000] [--jpeg-quality 90]
// Exit 0 done, 2 bad usage or unreadable source, 1 a write failed.
#include <cpl_conv.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <gdal_utils.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

struct Source {
  int w = 0, h = 0;
  std::vector<float> z;      // heights, NaN where nodata
  std::vector<uint8_t> rgb;  // 3 bytes per pixel
  double gt[6] = {0, 1, 0, 0, 0, -1};
  std::string wkt;
  bool hasNodata = false;
  double nodata = 0;
};

// Index into a source of size n of mosaic coordinate i, mirrored: 0..n-1, n-1..0, 0..
int mirror(int64_t i, int n) {
  const int64_t m = i % (2 * int64_t(n));
  return int(m < n ? m : 2 * int64_t(n) - 1 - m);
}

bool readSource(const std::string& dsm, const std::string& ortho, Source* s) {
  GDALDataset* d = GDALDataset::Open(dsm.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY);
  if (!d) return false;
  s->w = d->GetRasterXSize();
  s->h = d->GetRasterYSize();
  d->GetGeoTransform(s->gt);
  if (const OGRSpatialReference* srs = d->GetSpatialRef()) {
    char* wkt = nullptr;
    srs->exportToWkt(&wkt);
    s->wkt = wkt ? wkt : "";
    CPLFree(wkt);
  }
  GDALRasterBand* b = d->GetRasterBand(1);
  int has = 0;
  s->nodata = b->GetNoDataValue(&has);
  s->hasNodata = has;
  s->z.resize(size_t(s->w) * s->h);
  bool ok = b->RasterIO(GF_Read, 0, 0, s->w, s->h, s->z.data(), s->w, s->h, GDT_Float32, 0, 0, nullptr) == CE_None;
  GDALClose(d);
  if (!ok) return false;
  for (float& v : s->z)
    if (!std::isfinite(v) || (has && v == float(s->nodata))) v = NAN;
  if (ortho.empty()) return true;
  GDALDataset* o = GDALDataset::Open(ortho.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY);
  if (!o) return false;
  if (o->GetRasterXSize() != s->w || o->GetRasterYSize() != s->h || o->GetRasterCount() < 3) {
    std::fprintf(stderr, "make_real_mosaic: --ortho %s: not on the DSM's grid (needs %d x %d, 3 bands)\n", ortho.c_str(),
                 s->w, s->h);
    GDALClose(o);
    return false;
  }
  s->rgb.resize(size_t(s->w) * s->h * 3);
  int bands[3] = {1, 2, 3};
  ok = o->RasterIO(GF_Read, 0, 0, s->w, s->h, s->rgb.data(), s->w, s->h, GDT_Byte, 3, bands, 3, 3 * s->w, 1,
                   nullptr) == CE_None;
  GDALClose(o);
  return ok;
}

uint32_t hash2(uint32_t x, uint32_t y) {
  uint32_t h = x * 0x9E3779B1u ^ (y + 0x7F4A7C15u) * 0x85EBCA77u;
  h ^= h >> 15, h *= 0x2C1B3C6Du, h ^= h >> 12, h *= 0x297A2D39u, h ^= h >> 15;
  return h;
}

// A plausible orthophoto of the source surface (see the file comment).
void synthesiseOrtho(Source* s) {
  const int w = s->w, h = s->h;
  auto at = [&](int x, int y) { return s->z[size_t(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)]; };
  // Local ground: the lowest valid height within 12 m (24 px at 0.5 m), by a separable running minimum.
  const int r = std::max(1, int(std::lround(12.0 / std::fabs(s->gt[1]))));
  std::vector<float> rowMin(size_t(w) * h), ground(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float m = INFINITY;
      for (int k = std::max(0, x - r); k <= std::min(w - 1, x + r); ++k) {
        const float v = s->z[size_t(y) * w + k];
        if (v < m) m = v;  // NaN compares false
      }
      rowMin[size_t(y) * w + x] = m;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float m = INFINITY;
      for (int k = std::max(0, y - r); k <= std::min(h - 1, y + r); ++k) m = std::min(m, rowMin[size_t(k) * w + x]);
      ground[size_t(y) * w + x] = m;
    }
  const double px = std::fabs(s->gt[1]);
  const double lx = -0.5, ly = 0.5, lz = 0.707;  // sun in the north-west, 45 degrees up
  s->rgb.resize(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &s->rgb[(size_t(y) * w + x) * 3];
      const float z = at(x, y);
      if (std::isnan(z)) {
        p[0] = 38, p[1] = 58, p[2] = 74;  // water or no return
        continue;
      }
      auto zz = [&](int i, int j) {
        const float v = at(i, j);
        return std::isnan(v) ? z : v;
      };
      const double dzdx = (zz(x + 1, y) - zz(x - 1, y)) / (2 * px), dzdy = (zz(x, y - 1) - zz(x, y + 1)) / (2 * px);
      const double shade = std::clamp((-dzdx * lx - dzdy * ly + lz) / std::sqrt(dzdx * dzdx + dzdy * dzdy + 1), 0.0, 1.0);
      const double lap = std::fabs(zz(x + 1, y) + zz(x - 1, y) + zz(x, y + 1) + zz(x, y - 1) - 4 * z);
      const double above = z - ground[size_t(y) * w + x];
      const uint32_t patch = hash2(uint32_t(x / 16), uint32_t(y / 16));
      double c[3];
      if (above < 0.4) {  // ground: grass or paving, in patches
        if (patch % 3 == 0) c[0] = 150, c[1] = 142, c[2] = 128;
        else c[0] = 96, c[1] = 122, c[2] = 62;
      } else if (above < 2.5) {
        c[0] = 78, c[1] = 104, c[2] = 52;  // hedges, shrubs, cars
      } else if (lap > 0.6) {
        c[0] = 52, c[1] = 86, c[2] = 42;  // tree crowns: rough
      } else if (patch % 2 == 0) {
        c[0] = 168, c[1] = 86, c[2] = 64;  // tiled roofs
      } else {
        c[0] = 128, c[1] = 126, c[2] = 130;  // flat and slate roofs
      }
      const int noise = int(hash2(uint32_t(x), uint32_t(y)) % 17) - 8;
      for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::clamp(c[k] * (0.45 + 0.75 * shade) + noise, 0.0, 255.0));
    }
}

// Writes the mosaic window [x0, x0 + w) x [y0, y0 + h) of `s` to `path`.
bool writeWindow(const Source& s, bool ortho, int64_t x0, int64_t y0, int w, int h, int block, int jpegQuality,
                 const std::string& path) {
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  char** opts = nullptr;
  opts = CSLSetNameValue(opts, "TILED", "YES");
  opts = CSLSetNameValue(opts, "BLOCKXSIZE", std::to_string(block).c_str());
  opts = CSLSetNameValue(opts, "BLOCKYSIZE", std::to_string(block).c_str());
  opts = CSLSetNameValue(opts, "BIGTIFF", "IF_SAFER");
  if (ortho) {
    opts = CSLSetNameValue(opts, "COMPRESS", "JPEG");
    opts = CSLSetNameValue(opts, "PHOTOMETRIC", "YCBCR");
    opts = CSLSetNameValue(opts, "JPEG_QUALITY", std::to_string(jpegQuality).c_str());
  } else {
    opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
    opts = CSLSetNameValue(opts, "PREDICTOR", "3");
  }
  const std::string tmp = path + ".part";
  GDALDataset* d = gtiff->Create(tmp.c_str(), w, h, ortho ? 3 : 1, ortho ? GDT_Byte : GDT_Float32, opts);
  CSLDestroy(opts);
  if (!d) return false;
  double gt[6] = {s.gt[0] + x0 * s.gt[1], s.gt[1], 0, s.gt[3] + y0 * s.gt[5], 0, s.gt[5]};
  d->SetGeoTransform(gt);
  if (!s.wkt.empty()) d->SetProjection(s.wkt.c_str());
  bool ok = true;
  if (!ortho) {
    if (s.hasNodata) d->GetRasterBand(1)->SetNoDataValue(s.nodata);
  }
  std::vector<int> srcX(w);
  for (int i = 0; i < w; ++i) srcX[i] = mirror(x0 + i, s.w);
  // One row of blocks at a time: each block is compressed once, whole.
  std::vector<float> zrow;
  std::vector<uint8_t> crow;
  for (int by = 0; by < h && ok; by += block) {
    const int bh = std::min(block, h - by);
    if (ortho) crow.resize(size_t(w) * bh * 3);
    else zrow.resize(size_t(w) * bh);
    for (int j = 0; j < bh; ++j) {
      const int sy = mirror(y0 + by + j, s.h);
      for (int i = 0; i < w; ++i) {
        const size_t src = size_t(sy) * s.w + srcX[i];
        if (ortho) {
          for (int k = 0; k < 3; ++k) crow[(size_t(j) * w + i) * 3 + k] = s.rgb[src * 3 + k];
        } else {
          const float v = s.z[src];
          zrow[size_t(j) * w + i] = std::isnan(v) && s.hasNodata ? float(s.nodata) : v;
        }
      }
    }
    int bands[3] = {1, 2, 3};
    ok = ortho ? d->RasterIO(GF_Write, 0, by, w, bh, crow.data(), w, bh, GDT_Byte, 3, bands, 3, size_t(w) * 3, 1,
                             nullptr) == CE_None
               : d->GetRasterBand(1)->RasterIO(GF_Write, 0, by, w, bh, zrow.data(), w, bh, GDT_Float32, 0, 0,
                                               nullptr) == CE_None;
    d->FlushCache(false);
  }
  CPLErrorReset();
  GDALClose(d);  // writes the last blocks
  ok = ok && CPLGetLastErrorType() != CE_Failure;
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, path, ec);
  return ok && !ec;
}

bool buildVrt(const std::vector<std::string>& tiles, const std::string& path) {
  std::vector<const char*> names;
  for (const std::string& t : tiles) names.push_back(t.c_str());
  int err = 0;
  GDALDatasetH v = GDALBuildVRT(path.c_str(), int(names.size()), nullptr, names.data(), nullptr, &err);
  if (!v) return false;
  CPLErrorReset();
  GDALClose(v);
  return !err && CPLGetLastErrorType() != CE_Failure;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dsm, ortho, out;
  bool orthoFromSurface = false;
  int64_t width = 0, height = 0;
  int vrtTile = 2000, jpegQuality = 90;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "make_real_mosaic: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--dsm") dsm = next();
    else if (arg == "--ortho") ortho = next();
    else if (arg == "--ortho-from-surface") orthoFromSurface = true;
    else if (arg == "--width") width = std::atoll(next().c_str());
    else if (arg == "--height") height = std::atoll(next().c_str());
    else if (arg == "--out") out = next();
    else if (arg == "--vrt-tile") vrtTile = std::atoi(next().c_str());
    else if (arg == "--jpeg-quality") jpegQuality = std::atoi(next().c_str());
    else {
      std::fprintf(stderr, "make_real_mosaic: unknown option %s\n", arg.c_str());
      return 2;
    }
  }
  if (dsm.empty() || out.empty() || width < 1 || height < 1 || width > 1000000 || height > 1000000 || vrtTile < 256 ||
      (ortho.empty() == !orthoFromSurface)) {
    std::fprintf(stderr, "make_real_mosaic: needs --dsm, --out, --width, --height and one of --ortho, "
                         "--ortho-from-surface\n");
    return 2;
  }
  GDALAllRegister();
  CPLSetConfigOption("GDAL_CACHEMAX", "512");
  CPLSetConfigOption("GDAL_NUM_THREADS", "ALL_CPUS");
  Source s;
  if (!readSource(dsm, ortho, &s)) {
    std::fprintf(stderr, "make_real_mosaic: cannot read %s: %s\n", ortho.empty() ? dsm.c_str() : (dsm + " / " + ortho).c_str(),
                 CPLGetLastErrorMsg());
    return 2;
  }
  if (orthoFromSurface) synthesiseOrtho(&s);
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(out) / "tiles", ec);
  for (const bool o : {false, true}) {
    const std::string name = o ? "ortho" : "dsm";
    if (!writeWindow(s, o, 0, 0, int(width), int(height), 512, jpegQuality, out + "/" + name + ".tif")) {
      std::fprintf(stderr, "make_real_mosaic: cannot write %s/%s.tif: %s\n", out.c_str(), name.c_str(), CPLGetLastErrorMsg());
      return 1;
    }
    std::vector<std::string> tiles;
    for (int64_t y = 0, r = 0; y < height; y += vrtTile, ++r)
      for (int64_t x = 0, c = 0; x < width; x += vrtTile, ++c) {
        const std::string t = out + "/tiles/" + name + "_" + std::to_string(r) + "_" + std::to_string(c) + ".tif";
        if (!writeWindow(s, o, x, y, int(std::min<int64_t>(vrtTile, width - x)), int(std::min<int64_t>(vrtTile, height - y)),
                         256, jpegQuality, t)) {
          std::fprintf(stderr, "make_real_mosaic: cannot write %s: %s\n", t.c_str(), CPLGetLastErrorMsg());
          return 1;
        }
        tiles.push_back(std::filesystem::path(t).lexically_relative(out).string());
      }
    // Relative tile paths: build the VRT from inside OUT.
    const auto cwd = std::filesystem::current_path();
    std::filesystem::current_path(out);
    const bool ok = buildVrt(tiles, name + ".vrt");
    std::filesystem::current_path(cwd);
    if (!ok) {
      std::fprintf(stderr, "make_real_mosaic: cannot build %s/%s.vrt: %s\n", out.c_str(), name.c_str(), CPLGetLastErrorMsg());
      return 1;
    }
  }
  std::printf("%s: %lld x %lld from %s (%d x %d)\n", out.c_str(), (long long)width, (long long)height, dsm.c_str(), s.w, s.h);
  return 0;
}
