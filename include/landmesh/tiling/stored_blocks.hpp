// The blocks of a raster file as they are stored (the bytes before any
// decoding), hashed: `landmesh run --update`'s cheap way to find where an
// input changed without decoding it. Only the tiles whose reads reach a
// changed block need their inputs read and hashed again (update_run.cpp);
// the stored bytes of a block and the file's layout (below) decide its
// decoded pixels, so an unchanged block decodes to the same pixels.
//
// An adapter over GDAL's GeoTIFF driver (the blocks' offsets and sizes in
// the file). Files it cannot read that way (another format, a VRT, internal
// overviews, a mask band, JPEG compression, whose tables live outside the
// blocks) get an empty layout: every tile is then hashed in full.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "landmesh/core/status.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

struct StoredBlocks {
  // Everything besides the blocks' bytes that decides the decoded pixels
  // (driver, byte order, size, bands, types, nodata, scale, offset, block
  // size, compression, interleaving, predictor). Empty: not usable.
  std::string layout;
  int64_t width = 0, height = 0;         // pixels
  int64_t blockWidth = 0, blockHeight = 0;  // pixels
  std::vector<uint64_t> hashes;          // checksum64 of each block's stored bytes (all bands), by row * across + column

  int64_t across() const { return blockWidth > 0 ? (width + blockWidth - 1) / blockWidth : 0; }
  int64_t down() const { return blockHeight > 0 ? (height + blockHeight - 1) / blockHeight : 0; }
  bool usable() const { return !layout.empty() && static_cast<int64_t>(hashes.size()) == across() * down(); }
};

// Reads the stored blocks of bands 1..bands of the raster at `path` and
// hashes them into `out` (reads the whole file once, without decoding).
// out->layout stays empty, with Status ok, when the file cannot be read
// that way (header comment). kRuntime naming the file (after `option`, e.g.
// "--dsm") when a block cannot be read.
Status hashStoredBlocks(const std::string& path, const std::string& option, int bands, StoredBlocks* out);

// The pixel rectangles (original pixels, half-open, clipped to the raster)
// of the blocks that differ between `before` and `now`. Both must be
// usable() with the same layout and block grid (else the caller hashes
// every tile). Pure.
std::vector<PixelRect> changedBlockRects(const StoredBlocks& before, const StoredBlocks& now);

// True when `r` overlaps one of `rects` (half-open rectangles). Pure.
bool touchesAny(const PixelRect& r, const std::vector<PixelRect>& rects);

}  // namespace landmesh
