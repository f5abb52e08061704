// `landmesh run --update` (update_plan.hpp for which tiles and why), and the
// bookkeeping every one-machine run keeps for it in DIR/.landmesh:
//
//   seams/R_C.seam  each leaf tile's seam sides, the exact image its cut
//                   stage made (shard_codec.hpp), so that an update stitches
//                   a recomputed tile against its neighbours without
//                   computing them again
//   grids.json      the DSM's and the orthophoto's grids (size,
//                   georeferencing, CRS), which an update must find unchanged
//   blocks.json     the hashes of the inputs' stored blocks
//                   (stored_blocks.hpp), present only while every tile of the
//                   folder was made from the inputs they describe: an update
//                   reads and hashes again only the tiles whose reads reach a
//                   changed block (all of them without it)
//   manifest.jsonl  per tile, the hashes of its inputs, of its sides and of
//                   the neighbour sides it was stitched with (tile_hashes.hpp)
//   pieces/L/R_C.piece  with 3D Tiles, the piece each tile of level L gave
//                   its parent (shard_codec.hpp), and
//   lod/L/          level L's parents' records (manifest.hpp), each with the
//                   hashes of the children's pieces it was built from
//
// Private to pipeline/.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "landmesh/io/shard_codec.hpp"
#include "landmesh/pipeline/manifest.hpp"
#include "landmesh/pipeline/run_landmesh.hpp"
#include "landmesh/pipeline/tile_stages.hpp"
#include "landmesh/tiling/stored_blocks.hpp"
#include "lod_levels.hpp"

namespace landmesh {

// DIR/.landmesh/seams/R_C.seam.
std::filesystem::path seamImagePath(const std::filesystem::path& outDir, TileKey key);
// Writes tile `key`'s sides there (atomically). kRuntime naming the file.
Status storeSeamSides(const RunContext& ctx, TileKey key, const SeamSides& sides);

// DIR/.landmesh/pieces/L/R_C.piece.
std::filesystem::path pieceImagePath(const std::filesystem::path& outDir, int level, TileKey key);
// Stores the piece of level `level`'s tile piece.key and gives its image's
// checksum64 in *hash. kRuntime naming the file.
Status storeLodPiece(const RunContext& ctx, int level, const LodPiece& piece, uint64_t* hash);
// Level L's parents' records: DIR/.landmesh/lod/L, their files under
// DIR/tiles/lodL.
ManifestLocation lodRecordsLocation(const std::filesystem::path& outDir, int level);
// Starts a fresh record of every parent level of `lod` (a new run or a
// resume, which builds every parent again). kRuntime naming the folder.
Status createLodRecords(const RunContext& ctx, const nlohmann::json& fingerprint, LodLevels* lod);

// What grids.json holds for the run of `ctx`.
nlohmann::json inputGrids(const RunContext& ctx);
// Writes DIR/.landmesh/grids.json. kRuntime naming it.
Status writeInputGrids(const RunContext& ctx);

// The stored blocks of the run's DSM and orthophoto (bands 1..3; an
// unusable StoredBlocks when there is none or it cannot be read so).
struct InputBlocks {
  StoredBlocks dsm, ortho;
};
// Hashes them (reads both files once, without decoding). A file whose
// blocks cannot all be read (truncated, damaged) is left unusable instead:
// the tiles that read its damaged blocks then fail by name, as in any run.
void hashInputBlocks(const RunContext& ctx, InputBlocks* out);
// DIR/.landmesh/blocks.json: written once every tile was made from the
// inputs `blocks` describes (kRuntime naming it), removed before a run or
// an update writes any tile, read back (unusable when absent or damaged).
Status writeInputBlocks(const RunContext& ctx, const InputBlocks& blocks);
void forgetInputBlocks(const std::filesystem::path& outDir);
InputBlocks readInputBlocks(const std::filesystem::path& outDir);

// By tile index: 1 where the tile's inputs may differ from those its record
// was made from (tileReadFootprint reaches a block that changed between
// `before` and `now`, or the tile has no record), 0 where they cannot.
// Every tile is 1 when the blocks cannot tell (unusable, another layout or
// grid, an orthophoto added or gone). Pure.
std::vector<char> tilesToHash(const RunContext& ctx, const InputBlocks& before, const InputBlocks& now,
                              const std::map<int64_t, TileResult>& records);

// One update round's stand-ins: the neighbours of the round's tiles that the
// round does not write give their stored sides. Read-only, thread safe.
class StoredSides {
 public:
  // `sidesOnly`: by tile index; `records`: the folder's tiles (their side hashes).
  StoredSides(const RunContext& ctx, std::vector<char> sidesOnly, const std::map<int64_t, TileResult>& records)
      : ctx_(ctx), sidesOnly_(std::move(sidesOnly)), records_(records) {}
  bool sidesOnly(int64_t index) const { return sidesOnly_[static_cast<std::size_t>(index)] != 0; }
  // The tile's stored sides; false when the image is absent, damaged, or not
  // the sides its record names (the tile is then computed instead, as
  // --resume does, and not written).
  bool read(TileKey key, SeamSides* sides) const;

 private:
  const RunContext& ctx_;
  std::vector<char> sidesOnly_;
  const std::map<int64_t, TileResult>& records_;
};

// Brings the finished run in config.outDir up to date with its inputs as
// they are now, in rounds (update_plan.hpp), writing only files whose bytes
// change; byte-identical to a fresh run on the same inputs. kBadInput, one
// line, before any work: no landmesh run in the folder, a sharded run,
// another version's folder, other options, or a DSM or orthophoto whose
// size, georeferencing or CRS changed (a full run is needed). Returns like
// runLandmesh; report.json gains an "update" object.
Status runUpdate(const RunConfig& config, RunOutcome* outcome);

}  // namespace landmesh
