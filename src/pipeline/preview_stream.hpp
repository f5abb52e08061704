// preview.png while the tiles are made (the run's picture, DIR/preview.png).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "landmesh/core/status.hpp"
#include "landmesh/io/atomic_file.hpp"
#include "landmesh/io/preview_image.hpp"
#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {

// The picture's rows are encoded a band at a time, a tile row's band as
// soon as that row and every row north of it are done (their patches under
// DIR/.landmesh/preview composed, black where a tile has none), so the
// encoding runs beside the tiles still in the graph instead of alone after
// the last one. Each band is deflated on its own (PngBand) and kept in
// DIR/.landmesh/preview/R.band; a tile that writes its patch removes its
// row's band first (previewBandPath), so a kept band is always made of the
// patches there are, and is used as it is instead of being encoded again
// (--update, --resume). The file is the same whatever the finish order, the
// thread count, a resume or an update. The bytes go band by band (memory:
// one band) to an AtomicFileWriter,
// committed as preview.png by finish(), its temporary file removed if the
// run never gets there. Not thread safe: called from one thread at a time
// (the graph's serial done node, and before and after the graph).
// DIR/.landmesh/preview/R.band: tile row R's band of preview.png.
std::filesystem::path previewBandPath(const std::filesystem::path& outDir, int64_t tileRow);

class PreviewStream {
 public:
  explicit PreviewStream(const RunContext& ctx);
  // Tile k is done (written, resumed or failed).
  void tileDone(TileKey k);
  // The remaining rows (black below the last tile row's band), and
  // preview.png committed. kRuntime naming the file on failure.
  Status finish();

 private:
  void addBand(const PngBand& band);
  void addRows(int count);
  void emitBlackUpTo(int row);
  void emitTileRow(int64_t tileRow);

  const RunContext& ctx_;
  std::vector<int64_t> done_;  // per tile row: tiles done
  int64_t nextTileRow_ = 0;
  int nextPixelRow_ = 0;
  std::vector<uint8_t> band_;
  uint32_t adler_ = 1;  // of the rows encoded so far
  AtomicFileWriter file_;
  Status status_;
};

}  // namespace landmesh
