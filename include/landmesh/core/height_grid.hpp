// HeightGrid: one tile window of the sampled DSM (and, optionally, the
// orthophoto colour at each sampled pixel centre), as plain arrays.
//
// Row 0 is the northernmost row of the window, column 0 the westernmost,
// exactly like the raster. Invalid heights (DSM nodata, NaN, infinities) are
// stored as NaN; no triangle may touch one. `xs[i]` and `ys[j]` are the
// raster-frame coordinates (metres, see core/mesh.hpp) of the centre of
// sampled column i and row j; they are computed from integer pixel indices
// so two windows that share a column give it bit-identical coordinates.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "landmesh/core/mesh.hpp"

namespace landmesh {

// Heights beyond +-10 000 km are no heights: they are fill values a DSM
// forgot to declare as nodata (typically -3.4e38 or -1e30) and are read as
// invalid, like nodata, NaN and infinities.
constexpr float kMaxValidHeight = 1.0e7f;

struct HeightGrid {
  int width = 0;   // sampled columns in the window
  int height = 0;  // sampled rows in the window
  std::vector<float> z;      // width * height, row-major, NaN = invalid
  std::vector<Rgb> colors;   // empty, or width * height
  std::vector<double> xs;    // width: x (metres east of west edge) per column
  std::vector<double> ys;    // height: y (metres north of south edge) per row

  bool valid(int col, int row) const { return !std::isnan(z[index(col, row)]); }
  float at(int col, int row) const { return z[index(col, row)]; }
  std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(col);
  }
  bool hasColors() const { return !colors.empty(); }
};

}  // namespace landmesh
