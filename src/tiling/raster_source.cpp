#include "landmesh/tiling/raster_source.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <unordered_map>

namespace landmesh {
namespace {

void registerGdalOnce() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

std::string gdalMessage() {
  std::string m = CPLGetLastErrorMsg();
  CPLErrorReset();
  return m.empty() ? std::string("unknown GDAL error") : m;
}

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(GDALDataset::ToHandle(d)); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

DatasetPtr openReadOnly(const std::string& path) {
  registerGdalOnce();
  CPLErrorReset();
  return DatasetPtr(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
}

std::string crsDisplayName(const OGRSpatialReference& srs) {
  const char* auth = srs.GetAuthorityName(nullptr);
  const char* code = srs.GetAuthorityCode(nullptr);
  if (auth && code) return std::string(auth) + ":" + code;
  const char* name = srs.GetName();
  return name ? name : "unnamed CRS";
}

// The grid of decoded blocks of one raster: column and row edges (pixels)
// of its compressed blocks, so that reading one cell decodes each block it
// covers exactly once. A GeoTIFF's cells are its blocks (tiles or strips;
// runs of thin strips are joined); a VRT mosaic of equal tiled sources
// (the usual delivery) gets the blocks of every source, found through
// GDAL's LocationInfo; anything else 512 x 512 pixels.
struct CellGrid {
  std::vector<int64_t> xs, ys;  // edges, from 0 to the raster's size
  int64_t columns() const { return static_cast<int64_t>(xs.size()) - 1; }
  int64_t rows() const { return static_cast<int64_t>(ys.size()) - 1; }
};

std::vector<int64_t> regularEdges(int64_t size, int64_t step) {
  std::vector<int64_t> e;
  for (int64_t v = 0; v < size; v += step) e.push_back(v);
  e.push_back(size);
  return e;
}

// Edges of a mosaic of tiles `tile` pixels wide, each cut into blocks of `block`.
std::vector<int64_t> mosaicEdges(int64_t size, int64_t tile, int64_t block) {
  std::vector<int64_t> e;
  for (int64_t t = 0; t < size; t += tile)
    for (int64_t v = t; v < std::min(size, t + tile); v += block) e.push_back(v);
  e.push_back(size);
  return e;
}

CellGrid cellGridOf(GDALDataset& ds) {
  const int64_t w = ds.GetRasterXSize(), h = ds.GetRasterYSize();
  GDALRasterBand* band = ds.GetRasterBand(1);
  int bw = 0, bh = 0;
  band->GetBlockSize(&bw, &bh);
  CellGrid g;
  const std::string driver = ds.GetDriver() ? ds.GetDriver()->GetDescription() : "";
  if (driver == "VRT") {
    // The source under the first pixel, and its own blocks.
    const char* loc = band->GetMetadataItem("Pixel_0_0", "LocationInfo");
    std::string file;
    if (loc) {
      const std::string s = loc;
      const auto a = s.find("<File>"), b = s.find("</File>");
      if (a != std::string::npos && b != std::string::npos) file = s.substr(a + 6, b - a - 6);
    }
    CPLErrorReset();
    DatasetPtr src(file.empty() ? nullptr : GDALDataset::Open(file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
    CPLErrorReset();
    if (src) {
      int sbw = 0, sbh = 0;
      src->GetRasterBand(1)->GetBlockSize(&sbw, &sbh);
      g.xs = mosaicEdges(w, src->GetRasterXSize(), std::max(1, sbw));
      g.ys = mosaicEdges(h, src->GetRasterYSize(), std::max(1, sbh));
      return g;
    }
    bw = bh = 512;
  } else if (driver != "GTiff" || bw <= 0 || bh <= 0) {
    bw = bh = 512;
  }
  // Thin strips (a few rows each) are joined into cells of about 64 k pixels.
  const int64_t joined = std::max<int64_t>(1, (int64_t{1} << 16) / (int64_t{bw} * bh));
  g.xs = regularEdges(w, bw);
  g.ys = regularEdges(h, bh * (bw >= w ? joined : 1));
  return g;
}

// Decoded cells of one raster, shared by the readers of a run. Reading a
// cell decodes it outside the lock with the caller's own GDAL handle; a
// second reader asking for a cell being decoded waits for it. Least
// recently used cells go once the bytes exceed the budget.
class CellCache {
 public:
  using Cell = std::shared_ptr<const std::vector<uint8_t>>;
  using Decode = std::function<Status(int64_t column, int64_t row, std::vector<uint8_t>* bytes)>;

  CellCache(CellGrid grid, int64_t budgetBytes) : grid_(std::move(grid)), budget_(budgetBytes) {}
  const CellGrid& grid() const { return grid_; }

  // The cell, decoded here when no reader has it. A cell another reader is
  // decoding is waited for, or with `wait` false left: *out stays null.
  Status get(int64_t column, int64_t row, const Decode& decode, Cell* out, bool wait = true) {
    const int64_t key = row * grid_.columns() + column;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      auto it = entries_.find(key);
      if (it == entries_.end()) break;
      if (it->second.cell) {
        lru_.splice(lru_.begin(), lru_, it->second.lru);
        *out = it->second.cell;
        return Status::ok();
      }
      if (!wait) return Status::ok();
      ready_.wait(lock);  // another reader decodes it
    }
    entries_[key];  // in flight
    lock.unlock();
    auto bytes = std::make_shared<std::vector<uint8_t>>();
    Status s = decode(column, row, bytes.get());
    lock.lock();
    if (!s.isOk()) {
      entries_.erase(key);
      ready_.notify_all();
      return s;
    }
    Entry& e = entries_[key];
    e.cell = bytes;
    lru_.push_front(key);
    e.lru = lru_.begin();
    bytes_ += static_cast<int64_t>(bytes->size());
    while (bytes_ > budget_ && lru_.size() > 1) {
      const int64_t old = lru_.back();
      lru_.pop_back();
      bytes_ -= static_cast<int64_t>(entries_[old].cell->size());
      entries_.erase(old);
    }
    ready_.notify_all();
    *out = bytes;
    return Status::ok();
  }

 private:
  struct Entry {
    Cell cell;  // null while being decoded
    std::list<int64_t>::iterator lru;
  };
  CellGrid grid_;
  int64_t budget_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::unordered_map<int64_t, Entry> entries_;
  std::list<int64_t> lru_;  // most recently used first
  int64_t bytes_ = 0;
};

// Cells of the band a row (or column) of windows touches, plus one for the
// textures read a tile row later.
int64_t bandCells(const CellGrid& g, const ReadPattern& p) {
  auto across = [&](const std::vector<int64_t>& e) {
    const int64_t mean = std::max<int64_t>(1, (e.back() - e.front()) / (static_cast<int64_t>(e.size()) - 1));
    return (p.windowPixels + mean - 1) / mean + 3;
  };
  return p.byColumns ? g.rows() * std::min(g.columns(), across(g.xs)) : g.columns() * std::min(g.rows(), across(g.ys));
}

// One cache per raster file among the readers open at a time.
std::shared_ptr<CellCache> sharedCellCache(const std::string& path, GDALDataset& ds, int pixelBytes,
                                           const ReadPattern& pattern) {
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<CellCache>> caches;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto c = caches[path].lock()) return c;
  CellGrid grid = cellGridOf(ds);
  const int64_t cellBytes = [&] {
    int64_t widest = 1, tallest = 1;
    for (std::size_t k = 1; k < grid.xs.size(); ++k) widest = std::max(widest, grid.xs[k] - grid.xs[k - 1]);
    for (std::size_t k = 1; k < grid.ys.size(); ++k) tallest = std::max(tallest, grid.ys[k] - grid.ys[k - 1]);
    return widest * tallest * pixelBytes;
  }();
  auto c = std::make_shared<CellCache>(grid, bandCells(grid, pattern) * cellBytes);
  caches[path] = c;
  return c;
}

// Copies the pixels of [x0, x1) x [y0, y1) from the cells of `cache` into
// `dst` (row-major, (x1 - x0) pixels of pixelBytes per row).
Status readThroughCells(CellCache& cache, const CellCache::Decode& decode, int pixelBytes, int64_t x0, int64_t y0,
                        int64_t x1, int64_t y1, uint8_t* dst) {
  const CellGrid& g = cache.grid();
  auto first = [](const std::vector<int64_t>& e, int64_t v) {
    return static_cast<int64_t>(std::upper_bound(e.begin(), e.end(), v) - e.begin()) - 1;
  };
  const int64_t w = x1 - x0;
  // Cells another reader is decoding come last: meanwhile this one decodes
  // the others (neighbouring windows share their overlap's cells).
  std::vector<std::pair<int64_t, int64_t>> later;
  for (int pass = 0; pass < 2; ++pass)
    for (int64_t r = first(g.ys, y0); r < g.rows() && g.ys[r] < y1; ++r)
      for (int64_t c = first(g.xs, x0); c < g.columns() && g.xs[c] < x1; ++c) {
      const bool deferred = std::find(later.begin(), later.end(), std::make_pair(c, r)) != later.end();
      if (pass == 1 && !deferred) continue;
      if (pass == 0 && deferred) continue;
      CellCache::Cell cell;
      LANDMESH_RETURN_IF_ERROR(cache.get(c, r, decode, &cell, /*wait=*/pass == 1));
      if (!cell) {
        later.emplace_back(c, r);
        continue;
      }
      const int64_t cw = g.xs[c + 1] - g.xs[c];
      const int64_t ax = std::max(x0, g.xs[c]), bx = std::min(x1, g.xs[c + 1]);
      const int64_t ay = std::max(y0, g.ys[r]), by = std::min(y1, g.ys[r + 1]);
      for (int64_t y = ay; y < by; ++y)
        std::memcpy(dst + ((y - y0) * w + (ax - x0)) * pixelBytes,
                    cell->data() + ((y - g.ys[r]) * cw + (ax - g.xs[c])) * pixelBytes,
                    static_cast<std::size_t>((bx - ax) * pixelBytes));
    }
  return Status::ok();
}

}  // namespace

Status inspectRaster(const std::string& path, const std::string& option, RasterInfo* out) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::badInput(option + " " + path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) return Status::badInput(option + " " + path + ": is a folder, not a raster");
  DatasetPtr ds = openReadOnly(path);
  if (!ds) return Status::badInput(option + " " + path + ": not a raster GDAL can read (" + gdalMessage() + ")");
  RasterInfo info;
  info.path = path;
  info.width = ds->GetRasterXSize();
  info.height = ds->GetRasterYSize();
  info.bands = ds->GetRasterCount();
  if (info.bands < 1 || info.width < 1 || info.height < 1)
    return Status::badInput(option + " " + path + ": raster has no pixels or no band");
  if (ds->GetGeoTransform(info.geotransform.data()) != CE_None) {
    info.geotransform = {0, 1, 0, static_cast<double>(info.height), 0, -1};  // GDAL's default: 1 unit pixels
    CPLErrorReset();
  }
  if (const OGRSpatialReference* srs = ds->GetSpatialRef()) {
    char* wkt = nullptr;
    srs->exportToWkt(&wkt);
    info.crsWkt = wkt ? wkt : "";
    CPLFree(wkt);
    info.crsName = crsDisplayName(*srs);
  }
  GDALRasterBand* band = ds->GetRasterBand(1);
  info.dataType = GDALGetDataTypeName(band->GetRasterDataType());
  int has = 0;
  info.nodata = band->GetNoDataValue(&has);
  info.hasNodata = has != 0;
  info.scale = band->GetScale();
  info.offset = band->GetOffset();
  band->GetBlockSize(&info.blockWidth, &info.blockHeight);
  *out = info;
  return Status::ok();
}

Status assignCrs(const std::string& userCrs, const std::string& option, RasterInfo* r) {
  registerGdalOnce();
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(userCrs.c_str()) != OGRERR_NONE)
    return Status::badInput(option + " " + userCrs + ": not a CRS GDAL knows (e.g. EPSG:2154, or EPSG:32632+5773)");
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  r->crsWkt = wkt ? wkt : "";
  CPLFree(wkt);
  r->crsName = crsDisplayName(srs);
  return Status::ok();
}

Status validateInputs(const RasterInfo& dsm, const RasterInfo* ortho) {
  auto checkGeo = [](const RasterInfo& r, const std::string& option) -> Status {
    const auto& gt = r.geotransform;
    if (gt[2] != 0.0 || gt[4] != 0.0)
      return Status::badInput(option + " " + r.path + ": rotated geotransform is not supported (warp it north-up first)");
    if (!(gt[1] > 0.0) || !(gt[5] < 0.0))
      return Status::badInput(option + " " + r.path + ": geotransform must be north-up with positive pixel size");
    return Status::ok();
  };
  LANDMESH_RETURN_IF_ERROR(checkGeo(dsm, "--dsm"));
  if (dsm.bands != 1)
    return Status::badInput("--dsm " + dsm.path + ": has " + std::to_string(dsm.bands) + " bands, a DSM must have exactly one");
  GDALDataType type = GDALGetDataTypeByName(dsm.dataType.c_str());
  if (type == GDT_Unknown || GDALDataTypeIsComplex(type))
    return Status::badInput("--dsm " + dsm.path + ": band type " + dsm.dataType + " is not a real number type");
  if (!dsm.crsWkt.empty()) {
    // Degrees east and north beside heights in metres would stretch every
    // tile (and the 3D Tiles frame assumes CRS units of about a metre).
    OGRSpatialReference srs;
    srs.importFromWkt(dsm.crsWkt.c_str());
    if (srs.IsGeographic())
      return Status::badInput("--dsm " + dsm.path + ": its CRS (" + dsm.crsName +
                              ") is geographic, in degrees; reproject it to a projected CRS in metres first "
                              "(gdalwarp -t_srs EPSG:<UTM zone or national grid> IN OUT)");
  }
  if (!ortho) return Status::ok();
  LANDMESH_RETURN_IF_ERROR(checkGeo(*ortho, "--ortho"));
  if (ortho->bands < 3)
    return Status::badInput("--ortho " + ortho->path + ": has " + std::to_string(ortho->bands) + " band(s), needs at least 3 (RGB)");
  // Textures are 8-bit: 16-bit or floating-point colours would be clipped
  // to 255 (white tiles) without a word.
  if (ortho->dataType != "Byte")
    return Status::badInput("--ortho " + ortho->path + ": band type " + ortho->dataType +
                            ", landmesh reads 8-bit colour; convert it first (gdal_translate -ot Byte -scale MIN MAX 0 "
                            "255 IN OUT)");
  if (dsm.crsWkt.empty() != ortho->crsWkt.empty()) {
    return Status::badInput("--ortho " + ortho->path + ": CRS mismatch, " +
                            (ortho->crsWkt.empty() ? "the orthophoto has no CRS" : "the orthophoto is in " + ortho->crsName) +
                            " but the DSM " + (dsm.crsWkt.empty() ? "has none" : "is in " + dsm.crsName));
  }
  if (!dsm.crsWkt.empty()) {
    OGRSpatialReference a, b;
    a.importFromWkt(dsm.crsWkt.c_str());
    b.importFromWkt(ortho->crsWkt.c_str());
    if (!a.IsSame(&b))
      return Status::badInput("--ortho " + ortho->path + ": CRS mismatch, orthophoto is in " + ortho->crsName +
                              " but the DSM " + dsm.path + " is in " + dsm.crsName);
  }
  const double ix0 = std::max(dsm.west(), ortho->west()), ix1 = std::min(dsm.east(), ortho->east());
  const double iy0 = std::max(dsm.south(), ortho->south()), iy1 = std::min(dsm.north(), ortho->north());
  if (!(ix0 < ix1 && iy0 < iy1))
    return Status::badInput("--ortho " + ortho->path + ": does not overlap the DSM " + dsm.path);
  return Status::ok();
}

int64_t configureBlockCache() {
  registerGdalOnce();
  if (CPLGetConfigOption("GDAL_CACHEMAX", nullptr) != nullptr) return GDALGetCacheMax64();
  // A fixed budget, so that memory does not grow with the raster's width
  // either: blocks of a window's overlap rows that were evicted are read
  // again (from the operating system's file cache, usually).
  const int64_t bytes = int64_t{64} << 20;
  GDALSetCacheMax64(bytes);
  return bytes;
}

RasterFrame makeRasterFrame(const RasterInfo& dsm, int64_t sampling) {
  RasterFrame f;
  f.W = dsm.width;
  f.H = dsm.height;
  f.s = sampling;
  f.pixelW = dsm.pixelWidth();
  f.pixelH = dsm.pixelHeight();
  return f;
}

std::pair<int, int> textureSize(const RasterInfo& ortho, const Rect& ground) {
  const double w = (ground.xmax - ground.xmin) / ortho.pixelWidth();
  const double h = (ground.ymax - ground.ymin) / ortho.pixelHeight();
  return {std::max(1, static_cast<int>(std::lround(w))), std::max(1, static_cast<int>(std::lround(h)))};
}

int64_t readCacheBytes(const RasterInfo& dsm, const RasterInfo* ortho, const ReadPattern& pattern) {
  int64_t total = 0;
  auto add = [&](const RasterInfo& r, int pixelBytes) {
    DatasetPtr ds = openReadOnly(r.path);
    if (!ds) return;
    const CellGrid g = cellGridOf(*ds);
    int64_t widest = 1, tallest = 1;
    for (std::size_t k = 1; k < g.xs.size(); ++k) widest = std::max(widest, g.xs[k] - g.xs[k - 1]);
    for (std::size_t k = 1; k < g.ys.size(); ++k) tallest = std::max(tallest, g.ys[k] - g.ys[k - 1]);
    total += bandCells(g, pattern) * widest * tallest * pixelBytes;
  };
  add(dsm, 4);
  if (ortho) add(*ortho, 3);
  return total;
}

struct TileReader::Impl {
  RasterInfo dsmInfo;
  RasterInfo orthoInfo;
  bool hasOrtho = false;
  RasterFrame frame;
  DatasetPtr dsm;
  DatasetPtr ortho;
  std::shared_ptr<CellCache> dsmCells, orthoCells;  // shared with the run's other readers
  std::vector<float> original;  // scratch: original pixels of a window
  std::vector<uint8_t> scratch;
  std::vector<uint8_t> staging;  // scratch: orthophoto pixels read through the cells

  // Decodes one cell of the DSM (Float32) or the orthophoto (RGB) with this reader's handles.
  Status decodeDsmCell(int64_t c, int64_t r, std::vector<uint8_t>* bytes) {
    const CellGrid& g = dsmCells->grid();
    const int x = static_cast<int>(g.xs[c]), y = static_cast<int>(g.ys[r]);
    const int w = static_cast<int>(g.xs[c + 1] - g.xs[c]), h = static_cast<int>(g.ys[r + 1] - g.ys[r]);
    bytes->resize(static_cast<std::size_t>(w) * h * sizeof(float));
    CPLErrorReset();
    const CPLErr e = dsm->GetRasterBand(1)->RasterIO(GF_Read, x, y, w, h, bytes->data(), w, h, GDT_Float32, 0, 0, nullptr);
    dsm->FlushCache(false);  // the cell holds the pixels now: no second copy in GDAL's cache
    if (e != CE_None)
      return Status::runtime("--dsm " + dsmInfo.path + ": cannot read pixels [" + std::to_string(x) + "," +
                             std::to_string(x + w) + ") x [" + std::to_string(y) + "," + std::to_string(y + h) +
                             "): " + gdalMessage());
    return Status::ok();
  }
  Status decodeOrthoCell(int64_t c, int64_t r, std::vector<uint8_t>* bytes) {
    const CellGrid& g = orthoCells->grid();
    const int x = static_cast<int>(g.xs[c]), y = static_cast<int>(g.ys[r]);
    const int w = static_cast<int>(g.xs[c + 1] - g.xs[c]), h = static_cast<int>(g.ys[r + 1] - g.ys[r]);
    bytes->resize(static_cast<std::size_t>(w) * h * 3);
    int bands[3] = {1, 2, 3};
    CPLErrorReset();
    const CPLErr e = ortho->RasterIO(GF_Read, x, y, w, h, bytes->data(), w, h, GDT_Byte, 3, bands, 3,
                                     static_cast<GSpacing>(w) * 3, 1, nullptr);
    ortho->FlushCache(false);
    if (e != CE_None)
      return Status::runtime("--ortho " + orthoInfo.path + ": cannot read pixels near column " + std::to_string(x) +
                             ", row " + std::to_string(y) + ": " + gdalMessage());
    return Status::ok();
  }
};

TileReader::TileReader() : impl_(std::make_unique<Impl>()) {}
TileReader::~TileReader() = default;
bool TileReader::hasOrtho() const { return impl_->hasOrtho; }

Status TileReader::open(const RasterInfo& dsm, const RasterInfo* ortho, const RasterFrame& frame,
                        std::unique_ptr<TileReader>* out, const ReadPattern& pattern) {
  std::unique_ptr<TileReader> r(new TileReader());
  r->impl_->dsmInfo = dsm;
  r->impl_->frame = frame;
  r->impl_->dsm = openReadOnly(dsm.path);
  if (!r->impl_->dsm) return Status::runtime("--dsm " + dsm.path + ": cannot open (" + gdalMessage() + ")");
  r->impl_->dsmCells = sharedCellCache(dsm.path, *r->impl_->dsm, sizeof(float), pattern);
  if (ortho) {
    r->impl_->hasOrtho = true;
    r->impl_->orthoInfo = *ortho;
    r->impl_->ortho = openReadOnly(ortho->path);
    if (!r->impl_->ortho) return Status::runtime("--ortho " + ortho->path + ": cannot open (" + gdalMessage() + ")");
    r->impl_->orthoCells = sharedCellCache(ortho->path + "\n(rgb)", *r->impl_->ortho, 3, pattern);
  }
  *out = std::move(r);
  return Status::ok();
}

Status TileReader::readHeights(const PixelRect& window, HeightGrid* grid) {
  Impl& m = *impl_;
  const RasterFrame& f = m.frame;
  const int64_t s = f.s;
  const int64_t ox0 = window.x0 * s, oy0 = window.y0 * s;
  const int64_t ox1 = std::min(f.W, window.x1 * s), oy1 = std::min(f.H, window.y1 * s);
  const int64_t ow = ox1 - ox0, oh = oy1 - oy0;
  m.original.resize(static_cast<std::size_t>(ow * oh));
  LANDMESH_RETURN_IF_ERROR(readThroughCells(
      *m.dsmCells, [&m](int64_t c, int64_t r, std::vector<uint8_t>* b) { return m.decodeDsmCell(c, r, b); },
      sizeof(float), ox0, oy0, ox1, oy1, reinterpret_cast<uint8_t*>(m.original.data())));
  const bool hasNodata = m.dsmInfo.hasNodata;
  const float nodata = static_cast<float>(m.dsmInfo.nodata);
  // Stored values to heights (band scale and offset, e.g. centimetres in
  // UInt16; exact when they are 1 and 0), nodata to NaN: nodata is a stored
  // value, as GDAL defines it.
  const double scale = m.dsmInfo.scale, offset = m.dsmInfo.offset;
  for (float& v : m.original)
    v = std::isfinite(v) && !(hasNodata && v == nodata) ? static_cast<float>(double(v) * scale + offset)
                                                       : std::numeric_limits<float>::quiet_NaN();
  auto validValue = [](float v) { return std::isfinite(v) && std::fabs(v) <= kMaxValidHeight; };
  grid->width = static_cast<int>(window.width());
  grid->height = static_cast<int>(window.height());
  grid->z.assign(static_cast<std::size_t>(grid->width) * static_cast<std::size_t>(grid->height), 0.0f);
  grid->colors.clear();
  grid->xs.resize(static_cast<std::size_t>(grid->width));
  grid->ys.resize(static_cast<std::size_t>(grid->height));
  for (int i = 0; i < grid->width; ++i) grid->xs[i] = f.columnX(window.x0 + i);
  for (int j = 0; j < grid->height; ++j) grid->ys[j] = f.rowY(window.y0 + j);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (s == 1) {
    for (std::size_t k = 0; k < m.original.size(); ++k) grid->z[k] = validValue(m.original[k]) ? m.original[k] : nan;
    return Status::ok();
  }
  for (int j = 0; j < grid->height; ++j) {
    const int64_t r0 = j * s, r1 = std::min(oh, r0 + s);
    for (int i = 0; i < grid->width; ++i) {
      const int64_t c0 = i * s, c1 = std::min(ow, c0 + s);
      double sum = 0;
      int count = 0;
      for (int64_t r = r0; r < r1; ++r)
        for (int64_t c = c0; c < c1; ++c) {
          const float v = m.original[static_cast<std::size_t>(r * ow + c)];
          if (validValue(v)) sum += v, ++count;
        }
      grid->z[grid->index(i, j)] = count ? static_cast<float>(sum / count) : nan;
    }
  }
  return Status::ok();
}

Status TileReader::readTexture(const Rect& ground, int widthPx, int heightPx, std::vector<uint8_t>* rgb) {
  Impl& m = *impl_;
  rgb->assign(static_cast<std::size_t>(widthPx) * static_cast<std::size_t>(heightPx) * 3, 128);
  if (!m.hasOrtho) return Status::ok();
  const RasterInfo& o = m.orthoInfo;
  // Buffer pixel i spans ortho columns [fx0 + i*sx, fx0 + (i+1)*sx).
  const double fx0 = (m.dsmInfo.west() + ground.xmin - o.west()) / o.pixelWidth();
  const double fy0 = (o.north() - (m.dsmInfo.south() + ground.ymax)) / o.pixelHeight();
  const double sx = (ground.xmax - ground.xmin) / o.pixelWidth() / widthPx;
  const double sy = (ground.ymax - ground.ymin) / o.pixelHeight() / heightPx;
  // The buffer pixels whose centres fall inside the orthophoto.
  auto range = [](double f0, double step, int n, int64_t size) {
    int a = std::max(0, static_cast<int>(std::ceil((0.0 - f0) / step - 0.5)));
    int b = std::min(n, static_cast<int>(std::ceil((static_cast<double>(size) - f0) / step - 0.5)));
    return std::pair<int, int>(a, std::max(a, b));
  };
  auto [ia, ib] = range(fx0, sx, widthPx, o.width);
  auto [ja, jb] = range(fy0, sy, heightPx, o.height);
  if (ia >= ib || ja >= jb) return Status::ok();
  const int bw = ib - ia, bh = jb - ja;
  GDALRasterIOExtraArg extra;
  INIT_RASTERIO_EXTRA_ARG(extra);
  double dx = fx0 + ia * sx, dy = fy0 + ja * sy, dw = bw * sx, dh = bh * sy;
  dx = std::max(0.0, dx), dy = std::max(0.0, dy);
  dw = std::min(dw, static_cast<double>(o.width) - dx);
  dh = std::min(dh, static_cast<double>(o.height) - dy);
  const bool aligned = std::fabs(sx - 1.0) < 1e-9 && std::fabs(sy - 1.0) < 1e-9 &&
                       std::fabs(dx - std::round(dx)) < 1e-6 && std::fabs(dy - std::round(dy)) < 1e-6;
  int nx, ny, nw, nh;
  if (aligned) {
    nx = static_cast<int>(std::lround(dx)), ny = static_cast<int>(std::lround(dy));
    nw = std::min<int>(bw, static_cast<int>(o.width) - nx), nh = std::min<int>(bh, static_cast<int>(o.height) - ny);
  } else {
    extra.eResampleAlg = (sx > 1.0 || sy > 1.0) ? GRIORA_Average : GRIORA_Bilinear;
    extra.bFloatingPointWindowValidity = TRUE;
    extra.dfXOff = dx, extra.dfYOff = dy, extra.dfXSize = dw, extra.dfYSize = dh;
    nx = static_cast<int>(std::floor(dx)), ny = static_cast<int>(std::floor(dy));
    nw = std::max(1, std::min(static_cast<int>(o.width) - nx, static_cast<int>(std::ceil(dx + dw)) - nx));
    nh = std::max(1, std::min(static_cast<int>(o.height) - ny, static_cast<int>(std::ceil(dy + dh)) - ny));
  }
  int bands[3] = {1, 2, 3};
  uint8_t* dst = rgb->data() + (static_cast<std::size_t>(ja) * widthPx + ia) * 3;
  if (aligned) {
    // Same grid as the DSM: straight from the shared decoded cells.
    m.staging.resize(static_cast<std::size_t>(nw) * nh * 3);
    LANDMESH_RETURN_IF_ERROR(readThroughCells(
        *m.orthoCells, [&m](int64_t c, int64_t r, std::vector<uint8_t>* b) { return m.decodeOrthoCell(c, r, b); }, 3,
        nx, ny, int64_t{nx} + nw, int64_t{ny} + nh, m.staging.data()));
    for (int j = 0; j < nh; ++j)
      std::memcpy(dst + static_cast<std::size_t>(j) * widthPx * 3, m.staging.data() + static_cast<std::size_t>(j) * nw * 3,
                  static_cast<std::size_t>(nw) * 3);
    return Status::ok();
  }
  CPLErrorReset();
  if (m.ortho->RasterIO(GF_Read, nx, ny, nw, nh, dst, aligned ? nw : bw, aligned ? nh : bh, GDT_Byte, 3, bands, 3,
                        static_cast<GSpacing>(widthPx) * 3, 1, aligned ? nullptr : &extra) != CE_None) {
    return Status::runtime("--ortho " + o.path + ": cannot read pixels near column " + std::to_string(nx) + ", row " +
                           std::to_string(ny) + ": " + gdalMessage());
  }
  return Status::ok();
}

Status TileReader::readColors(const PixelRect& window, HeightGrid* grid) {
  if (!impl_->hasOrtho) return Status::ok();
  const RasterFrame& f = impl_->frame;
  const Rect ground{f.edgeX(window.x0), f.edgeY(window.y1), f.edgeX(window.x1), f.edgeY(window.y0)};
  LANDMESH_RETURN_IF_ERROR(readTexture(ground, static_cast<int>(window.width()), static_cast<int>(window.height()),
                                       &impl_->scratch));
  grid->colors.resize(static_cast<std::size_t>(grid->width) * static_cast<std::size_t>(grid->height));
  const std::vector<uint8_t>& px = impl_->scratch;
  for (std::size_t k = 0; k < grid->colors.size(); ++k) {
    grid->colors[k] = {px[3 * k] / 255.0f, px[3 * k + 1] / 255.0f, px[3 * k + 2] / 255.0f};
  }
  return Status::ok();
}

}  // namespace landmesh
