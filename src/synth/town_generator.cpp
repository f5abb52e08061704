// Public entry points of the synthetic town: windowed rendering (heights,
// colours, cover classes) and the streaming GeoTIFF writer. The scene itself
// is in town_scene.cpp, its colours in town_palette.cpp.
#include "landmesh/synth/town_generator.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <system_error>
#include <vector>

#include "town_palette.hpp"
#include "town_scene.hpp"

namespace landmesh {
namespace {

using synth::TownSample;
using synth::TownScene;

constexpr int64_t kParallelFromPixels = 1 << 16;  // smaller windows render on the calling thread
constexpr int kStripRows = 256;                   // = GeoTIFF block height: each strip fills whole blocks
constexpr int kBlockSize = 256;

// Any output may be null. Pointers are to the window's first pixel.
struct WindowOutputs {
  float* heights = nullptr;  // w * h
  uint8_t* rgb = nullptr;    // w * h * 3
  uint8_t* cover = nullptr;  // w * h
};

void renderRow(const TownScene& scene, int64_t x0, int64_t row, int64_t w, float* heights, uint8_t* rgb,
               uint8_t* cover) {
  const double y = scene.northOf(row);
  TownScene::Memo memo;  // a cache: rows give the same values in any window
  for (int64_t i = 0; i < w; ++i) {
    const int64_t col = x0 + i;
    const TownSample s = scene.sample(col, row, memo);
    const uint64_t h = scene.pixelHash(col, row);
    if (heights) {
      if (scene.isHole(col, row, memo)) {
        heights[i] = kTownNodata;
      } else {
        double z = s.height + TownScene::sensorNoise(h);
        if (s.material == synth::Material::kTree) z += TownScene::crownRoughness(h);
        heights[i] = static_cast<float>(z);
      }
    }
    if (rgb) synth::townColour(scene, s, scene.eastOf(col), y, h, memo, rgb + 3 * i);
    if (cover) cover[i] = static_cast<uint8_t>(synth::coverOf(s.material));
  }
}

void renderWindow(const TownScene& scene, int64_t x0, int64_t y0, int64_t w, int64_t h, const WindowOutputs& out) {
  if (w <= 0 || h <= 0) return;
  const auto rows = [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t j = r.begin(); j < r.end(); ++j) {
      const int64_t offset = j * w;
      renderRow(scene, x0, y0 + j, w, out.heights ? out.heights + offset : nullptr,
                out.rgb ? out.rgb + 3 * offset : nullptr, out.cover ? out.cover + offset : nullptr);
    }
  };
  if (w * h < kParallelFromPixels) {
    rows(tbb::blocked_range<int64_t>(0, h));
  } else {
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, h), rows);
  }
}

Status validate(const TownOptions& o) {
  constexpr int64_t kMaxSide = std::numeric_limits<int>::max();  // GDAL sizes are int
  if (o.width < 1 || o.height < 1 || o.width > kMaxSide || o.height > kMaxSide) {
    return Status::badInput("synthetic town: width and height must be 1.." + std::to_string(kMaxSide) + " pixels, got " +
                            std::to_string(o.width) + " x " + std::to_string(o.height));
  }
  if (!(o.pixelSize > 0.0) || !std::isfinite(o.pixelSize)) {
    return Status::badInput("synthetic town: pixel size must be a positive number of metres, got " +
                            std::to_string(o.pixelSize));
  }
  if (!(o.holeFraction >= 0.0 && o.holeFraction <= 0.5)) {
    return Status::badInput("synthetic town: hole fraction must be in [0, 0.5], got " + std::to_string(o.holeFraction));
  }
  if (!std::isfinite(o.west) || !std::isfinite(o.north)) {
    return Status::badInput("synthetic town: west and north must be finite");
  }
  return Status::ok();
}

// Routes GDAL errors of this thread into CPLGetLastErrorMsg() instead of
// stderr while alive: they come back inside the Status.
class QuietGdalErrors {
 public:
  QuietGdalErrors() { CPLPushErrorHandler(CPLQuietErrorHandler); }
  ~QuietGdalErrors() { CPLPopErrorHandler(); }
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
};

struct DatasetCloser {
  void operator()(GDALDataset* ds) const { GDALClose(GDALDataset::ToHandle(ds)); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

std::string lastGdalError() {
  const char* msg = CPLGetLastErrorMsg();
  return (msg && *msg) ? std::string(msg) : std::string("unknown GDAL error");
}

Status gdalFailure(const std::string& what, const std::string& path) {
  return Status::runtime("cannot " + what + " " + path + ": " + lastGdalError());
}

// One output GeoTIFF, written under path + ".tmp" until finished.
struct OutputFile {
  std::string path;
  std::string tmpPath;
  DatasetPtr ds;
};

Status createGeoTiff(const TownOptions& o, const OGRSpatialReference& srs, bool rgb, OutputFile* file) {
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!driver) return Status::runtime("GDAL has no GTiff driver, needed for " + file->path);
  file->tmpPath = file->path + ".tmp";
  const std::string block = std::to_string(kBlockSize);
  CPLStringList co;
  co.SetNameValue("TILED", "YES");
  co.SetNameValue("BLOCKXSIZE", block.c_str());
  co.SetNameValue("BLOCKYSIZE", block.c_str());
  co.SetNameValue("BIGTIFF", "IF_SAFER");
  if (rgb) {
    co.SetNameValue("PHOTOMETRIC", "RGB");
    co.SetNameValue("INTERLEAVE", "PIXEL");
  }
  CPLErrorReset();
  file->ds.reset(driver->Create(file->tmpPath.c_str(), static_cast<int>(o.width), static_cast<int>(o.height),
                                rgb ? 3 : 1, rgb ? GDT_Byte : GDT_Float32, co.List()));
  if (!file->ds) return gdalFailure("create", file->path);
  double geoTransform[6] = {o.west, o.pixelSize, 0.0, o.north, 0.0, -o.pixelSize};
  if (file->ds->SetGeoTransform(geoTransform) != CE_None || file->ds->SetSpatialRef(&srs) != CE_None) {
    return gdalFailure("georeference", file->path);
  }
  if (!rgb && file->ds->GetRasterBand(1)->SetNoDataValue(kTownNodata) != CE_None) {
    return gdalFailure("set nodata of", file->path);
  }
  return Status::ok();
}

// One strip of both rasters, rendered in one pass.
struct Strip {
  int64_t y0 = 0, rows = 0;
  std::vector<float> heights;
  std::vector<uint8_t> rgb;
};

void renderStrip(const TownScene& scene, const TownOptions& o, int64_t y0, bool withRgb, Strip* strip) {
  strip->y0 = y0;
  strip->rows = std::min<int64_t>(kStripRows, o.height - y0);
  strip->heights.resize(static_cast<size_t>(o.width * strip->rows));
  if (withRgb) strip->rgb.resize(static_cast<size_t>(o.width * strip->rows * 3));
  renderWindow(scene, 0, y0, o.width, strip->rows,
               {strip->heights.data(), withRgb ? strip->rgb.data() : nullptr, nullptr});
}

// Writes a strip, then flushes GDAL's block cache so it never holds more
// than the strip being written (its default is 5 % of RAM).
Status writeStrip(const Strip& strip, int64_t width, OutputFile* dsm, OutputFile* ortho) {
  const int w = static_cast<int>(width), rows = static_cast<int>(strip.rows), y0 = static_cast<int>(strip.y0);
  CPLErrorReset();
  if (dsm->ds->GetRasterBand(1)->RasterIO(GF_Write, 0, y0, w, rows, const_cast<float*>(strip.heights.data()), w, rows,
                                          GDT_Float32, 0, 0, nullptr) != CE_None) {
    return gdalFailure("write", dsm->path);
  }
  dsm->ds->FlushCache(false);
  if (CPLGetLastErrorType() >= CE_Failure) return gdalFailure("write", dsm->path);
  if (ortho) {
    const GSpacing pixel = 3, line = 3 * static_cast<GSpacing>(w);
    if (ortho->ds->RasterIO(GF_Write, 0, y0, w, rows, const_cast<uint8_t*>(strip.rgb.data()), w, rows, GDT_Byte, 3,
                            nullptr, pixel, line, 1, nullptr) != CE_None) {
      return gdalFailure("write", ortho->path);
    }
    ortho->ds->FlushCache(false);
    if (CPLGetLastErrorType() >= CE_Failure) return gdalFailure("write", ortho->path);
  }
  return Status::ok();
}

Status closeFile(OutputFile* file) {
  CPLErrorReset();
  file->ds.reset();
  if (CPLGetLastErrorType() >= CE_Failure) return gdalFailure("finish", file->path);
  return Status::ok();
}

Status renameFinished(const OutputFile& file) {
  std::error_code ec;
  std::filesystem::rename(file.tmpPath, file.path, ec);
  if (ec) return Status::runtime("cannot rename " + file.tmpPath + " to " + file.path + ": " + ec.message());
  return Status::ok();
}

void discard(OutputFile* file) {
  file->ds.reset();
  if (file->tmpPath.empty()) return;
  std::error_code ec;
  std::filesystem::remove(file->tmpPath, ec);
}

// Renders strip k + 1 on the TBB workers while this thread hands strip k to
// GDAL: GDAL is only ever called from this thread.
Status streamStrips(const TownOptions& o, OutputFile* dsm, OutputFile* ortho) {
  const TownScene scene(o);
  const bool withRgb = ortho != nullptr;
  Strip strips[2];
  renderStrip(scene, o, 0, withRgb, &strips[0]);
  tbb::task_group next;
  int current = 0;
  for (int64_t y0 = 0; y0 < o.height; y0 += kStripRows) {
    const int64_t nextY0 = y0 + kStripRows;
    Strip* following = &strips[1 - current];
    if (nextY0 < o.height) next.run([&, nextY0, following] { renderStrip(scene, o, nextY0, withRgb, following); });
    const Status written = writeStrip(strips[current], o.width, dsm, ortho);
    next.wait();
    LANDMESH_RETURN_IF_ERROR(written);
    current = 1 - current;
  }
  return Status::ok();
}

Status writeFiles(const TownOptions& o, OutputFile* dsm, OutputFile* ortho) {
  OGRSpatialReference srs;
  if (srs.importFromEPSG(o.epsg) != OGRERR_NONE) {
    return Status::badInput("synthetic town: unknown CRS EPSG:" + std::to_string(o.epsg));
  }
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  LANDMESH_RETURN_IF_ERROR(createGeoTiff(o, srs, false, dsm));
  if (ortho) LANDMESH_RETURN_IF_ERROR(createGeoTiff(o, srs, true, ortho));
  try {
    LANDMESH_RETURN_IF_ERROR(streamStrips(o, dsm, ortho));
  } catch (const std::exception& e) {  // strip buffers: std::bad_alloc
    return Status::runtime("cannot write " + dsm->path + (ortho ? " and " + ortho->path : "") + ": " + e.what());
  }
  LANDMESH_RETURN_IF_ERROR(closeFile(dsm));
  if (ortho) LANDMESH_RETURN_IF_ERROR(closeFile(ortho));
  LANDMESH_RETURN_IF_ERROR(renameFinished(*dsm));
  if (ortho) LANDMESH_RETURN_IF_ERROR(renameFinished(*ortho));
  return Status::ok();
}

}  // namespace

void renderTownHeights(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, float* out) {
  renderWindow(TownScene(options), x0, y0, w, h, {out, nullptr, nullptr});
}

void renderTownColors(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, uint8_t* rgb) {
  renderWindow(TownScene(options), x0, y0, w, h, {nullptr, rgb, nullptr});
}

void renderTownCover(const TownOptions& options, int64_t x0, int64_t y0, int64_t w, int64_t h, uint8_t* cover) {
  renderWindow(TownScene(options), x0, y0, w, h, {nullptr, nullptr, cover});
}

Status writeTownGeoTiffs(const TownOptions& options, const std::string& dsmPath, const std::string& orthoPath) {
  LANDMESH_RETURN_IF_ERROR(validate(options));
  if (dsmPath.empty()) return Status::badInput("synthetic town: no DSM path given");
  GDALAllRegister();
  const QuietGdalErrors quiet;
  OutputFile dsm{dsmPath, "", nullptr}, ortho{orthoPath, "", nullptr};
  const Status status = writeFiles(options, &dsm, orthoPath.empty() ? nullptr : &ortho);
  if (!status.isOk()) {
    discard(&dsm);
    discard(&ortho);
  }
  return status;
}

}  // namespace landmesh
