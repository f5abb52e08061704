// The hashes `landmesh run --update` compares (update_plan.hpp), computed
// by every run and kept in the manifest.
//
// A leaf tile's inputs are exactly what the pipeline reads for it, as it
// reads it (so that nothing the tile depends on escapes, and nothing it does
// not depend on counts): the heights of its mesh window from the read stage
// (after --fill-holes, which reads its own margin), the orthophoto colours
// at its sampled pixels when colour joins the simplification, and its
// core's texture as the write stage reads it. The options are not in it:
// they are compared as a whole. Its neighbours reach the tile's bytes only
// through their seam sides, hashed apart.
//
// 64-bit hashes (checksum64 of each part, combined in a fixed order), not
// cryptographic: they tell a changed input from an unchanged one.
#pragma once

#include <cstdint>
#include <vector>

#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {

// The read stage's part: the window's heights and colours (none when
// colour plays no part).
uint64_t gridInputsHash(const HeightGrid& grid);
// The write stage's part added: the core's texture (RGB) as it was read.
uint64_t withTextureHash(uint64_t gridHash, const std::vector<uint8_t>& rgb);
// --ratio: the tile's share of the budget (ratio_pass.hpp) added.
uint64_t withBudgetHash(uint64_t gridHash, const TileBudget& budget);
// A seam side, every field of every point (positions, slide intervals, links).
uint64_t seamSideHash(const std::vector<SeamPoint>& side);

// The original pixels of the DSM and of the orthophoto (half-open, clipped
// to each raster; empty where the tile reads none) that tile `key`'s reads
// can reach: its mesh window with --fill-holes' margin, times the sampling,
// in the DSM; the same ground in the orthophoto's pixels (colours and
// texture are read inside it). Both with a margin of 2 pixels for GDAL's
// resampling and rounding: a change of the stored pixels outside them does
// not change the tile's inputs. Pure.
struct TileFootprint {
  PixelRect dsm, ortho;
};
TileFootprint tileReadFootprint(const RunContext& ctx, TileKey key);

// What a run would record as tile `key`'s input hash, read through `reader`
// (the calling thread's) without meshing: readStage, then the texture read
// of writeStage when there is an orthophoto. The read's status names the
// file and the tile on failure.
Status tileInputHash(const RunContext& ctx, TileReader& reader, TileKey key, uint64_t* hash);

}  // namespace landmesh
