// preview.png: a shaded, textured top-down picture of the whole result, for
// people who would rather look than read. Each tile paints its own patch
// (the preview pixels whose centres lie in its core) right after it is
// written; the run composes and encodes the patches a tile row at a time
// as the rows finish (PngBand), so memory stays bounded (the picture
// is at most kPreviewMaxSide pixels on its long side, one band of it in
// memory) and a resumed run can reuse the patches of the tiles it skips.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/core/status.hpp"
#include "landmesh/texture/texture_tile.hpp"

namespace landmesh {

constexpr int kPreviewMaxSide = 2048;

// The preview's pixel grid over the raster frame: column 0 at x = 0, row 0
// at the north edge y = heightMetres.
struct PreviewGrid {
  double pixel = 1;  // metres per preview pixel
  int width = 1, height = 1;
  double heightMetres = 0;
  // A grid no larger than maxSide pixels and no finer than `minPixel`.
  static PreviewGrid fit(double widthMetres, double heightMetres, double minPixel, int maxSide = kPreviewMaxSide);
};

// One tile's patch: the preview pixels [x0, x0+w) x [y0, y0+h).
struct PreviewPatch {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  std::vector<uint8_t> rgb;  // w * h * 3; untouched pixels stay black
};

// Paints `mesh` (raster frame metres) into the patch of `core`: hill shading
// from the north-west times the texture colour (rgb, tw x th, row 0 north;
// null: light grey). Pure function of its inputs.
PreviewPatch paintPreviewPatch(const PreviewGrid& grid, const Rect& core, const TileMesh& mesh,
                               const std::vector<Uv>& uv, const uint8_t* rgb, int tw, int th);

// Serialises a patch (for DIR/.landmesh/preview) and reads it back.
std::string encodePatch(const PreviewPatch& patch);
bool decodePatch(const std::string& bytes, PreviewPatch* patch);

// The preview rows [first, second) whose pixel centres lie in (ymin, ymax]
// (metres of the raster frame): a patch's rows for a core of that extent.
std::pair<int, int> previewRows(const PreviewGrid& grid, double ymin, double ymax);

// preview.png as the runs write it: bands of rows, each band's rows (Sub
// filter) deflated on their own (zlib level 1, ended by a sync flush, so a
// band's bytes depend on its rows alone) in one IDAT chunk of its own, so
// that a band whose rows did not change is kept as it is by --update: the
// file's bytes are the same whichever bands were kept.
//
//   pngHead(w, h) + band 1 .idat + ... + band n .idat + pngTail(adler)
//
// is a valid PNG of w x h pixels when the bands' rows add up to h; `adler`
// is combinePngAdler over the bands in order, from 1.
struct PngBand {
  int rows = 0;           // rows of the band
  std::string idat;       // its IDAT chunk (length, type, data, CRC)
  uint32_t adler = 1;     // adler32 of its filtered rows
  uint64_t rawBytes = 0;  // their length: rows * (1 + width * 3)
};
// Encodes `rows` rows of `width` RGB pixels (north first). kRuntime on failure.
Status encodePngBand(const uint8_t* rgb, int width, int rows, PngBand* band);
std::string pngHead(int width, int height);  // signature, IHDR and the zlib header's IDAT chunk
uint32_t combinePngAdler(uint32_t adler, const PngBand& next);
std::string pngTail(uint32_t adler);  // the final deflate block, the adler32, IEND
// A band as DIR/.landmesh/preview keeps it (with a checksum), and read back
// (false when damaged).
std::string packPngBand(const PngBand& band);
bool unpackPngBand(const std::string& bytes, PngBand* band);

// Encodes an RGB image (row-major, 3 bytes a pixel) as PNG: one PngBand of
// every row. kRuntime on failure.
Status encodePng(const std::vector<uint8_t>& rgb, int width, int height, std::string* png);

}  // namespace landmesh
