// Windowed reading of the DSM and the orthophoto through GDAL (step 1's
// input side). Only each tile's window is ever read, never the whole raster.
//
// This is an adapter: GDAL types stay inside src/tiling/raster_source.cpp;
// every GDAL failure becomes a Status whose message names the file (and the
// caller adds the tile). A TileReader owns its own GDAL datasets and must be
// used by one thread at a time (GDAL 3.6 datasets are not thread safe); the
// pipeline keeps one per worker thread.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/raster_frame.hpp"
#include "landmesh/core/status.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

// What a raster is, read from its header (no pixel is read).
struct RasterInfo {
  std::string path;
  int64_t width = 0, height = 0;  // pixels
  int bands = 0;
  std::string dataType;                  // GDAL name, e.g. "Float32"
  std::array<double, 6> geotransform{};  // GDAL order
  std::string crsWkt;                    // empty when the raster has no CRS
  std::string crsName;                   // e.g. "EPSG:2154" or the CRS's name
  bool hasNodata = false;
  double nodata = 0;                    // in stored units (before scale and offset)
  double scale = 1, offset = 0;         // band 1: height = stored * scale + offset
  int blockWidth = 0, blockHeight = 0;  // band 1's natural block

  double west() const { return geotransform[0]; }
  double north() const { return geotransform[3]; }
  double pixelWidth() const { return geotransform[1]; }
  double pixelHeight() const { return -geotransform[5]; }
  double east() const { return west() + pixelWidth() * static_cast<double>(width); }
  double south() const { return north() - pixelHeight() * static_cast<double>(height); }
};

// Opens `path` and fills `out`. `option` names the command-line option the
// path came from (e.g. "--dsm") for the message. kBadInput when the file is
// missing, unreadable or not a raster GDAL can open.
Status inspectRaster(const std::string& path, const std::string& option, RasterInfo* out);

// Gives `r` the CRS `userCrs` (anything GDAL's SetFromUserInput reads,
// e.g. "EPSG:2154+5720"), replacing the file's, as --crs does. kBadInput
// naming `option` when GDAL cannot read it.
Status assignCrs(const std::string& userCrs, const std::string& option, RasterInfo* r);

// Checks that `dsm` can be meshed (one numeric band, north-up, not rotated)
// and that `ortho` (when given) has at least 3 bands, is in the same CRS and
// overlaps the DSM. kBadInput with one line naming the file otherwise.
Status validateInputs(const RasterInfo& dsm, const RasterInfo* ortho);

// Bounds GDAL's block cache (default: 5 % of RAM, filled as the raster is
// read) to a fixed 64 MB, so that peak memory depends on neither the
// raster's height nor its width. Leaves it alone when the user set
// GDAL_CACHEMAX. Returns the bytes set.
int64_t configureBlockCache();

// The raster frame of a DSM for sampling rate s.
RasterFrame makeRasterFrame(const RasterInfo& dsm, int64_t sampling);

// How a run's windows walk the raster, so that the readers can keep the
// decoded blocks the next windows need: the band of blocks one row (or
// column) of windows touches, overlap included, plus one row for the
// textures read when a tile is written, one row later.
struct ReadPattern {
  int64_t windowPixels = 512;  // side of the largest window, original pixels
  bool byColumns = false;      // windows stream column by column (else row by row)
};

// Bytes of decoded blocks the readers of one input keep for `pattern`
// (DSM and orthophoto together; each block once whatever the threads).
int64_t readCacheBytes(const RasterInfo& dsm, const RasterInfo* ortho, const ReadPattern& pattern);

class TileReader {
 public:
  ~TileReader();
  TileReader(const TileReader&) = delete;
  TileReader& operator=(const TileReader&) = delete;

  // Opens its own handles on the DSM and (if non-null) the orthophoto.
  // Readers opened on the same files at the same time share one cache of
  // decoded blocks (thread-safe; a block is decoded by one reader, the others
  // wait for it), sized for `pattern`: a compressed block is decoded about
  // once per run, whatever the thread count. Each reader decodes with its
  // own GDAL handles.
  static Status open(const RasterInfo& dsm, const RasterInfo* ortho, const RasterFrame& frame,
                     std::unique_ptr<TileReader>* out, const ReadPattern& pattern = {});

  // Reads the sampled pixels of `window` (sampled pixel indices) into `grid`:
  // z (mean of the valid original pixels of each s x s block, each as the
  // band's scale and offset make it, stored * scale + offset; NaN where none
  // is valid: nodata, NaN, infinite or beyond kMaxValidHeight), xs and ys.
  // `colors` is cleared.
  Status readHeights(const PixelRect& window, HeightGrid* grid);

  // Fills grid->colors with the orthophoto colour at each sampled pixel of
  // `window` (resampled to the DSM's sampled grid; grey outside the ortho).
  Status readColors(const PixelRect& window, HeightGrid* grid);

  // Reads the orthophoto over `ground` (raster frame metres) resampled to
  // widthPx x heightPx pixels, row 0 at the north, RGB interleaved; parts
  // outside the orthophoto are mid grey.
  Status readTexture(const Rect& ground, int widthPx, int heightPx, std::vector<uint8_t>* rgb);

  bool hasOrtho() const;

 private:
  TileReader();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Texture size (pixels) for a core of `ground` extent: the orthophoto's own
// resolution over that extent, at least 1 pixel.
std::pair<int, int> textureSize(const RasterInfo& ortho, const Rect& ground);

}  // namespace landmesh
