// What one shard of a sharded run computes, and in which order.
//
// Shard K's own tiles are its blocks' (shard_plan.hpp); it writes only
// those. A tile's final bytes depend on its own window and on the seam
// sides of its four neighbours, so the shard also needs the seam sides of
// its halo: the tiles of other shards beside its own. For each halo tile it
// reads the seam image the owning shard parked (shard_folder.hpp: seams/),
// or, when that shard has not got there yet, meshes the halo tile itself up
// to its cut, which gives the same seam bit for bit (every step is a pure
// function of the tile's window). Either way the shard's edge tiles end
// with the bytes of a one-machine run.
//
// Own edge tiles (those with a neighbour in another shard) are read first,
// so that their seam images are parked early for neighbour shards running
// at the same time; then the other own tiles and the halo follow in stream
// order, so that a halo tile is looked for as late as its seam is needed.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "landmesh/pipeline/tile_work.hpp"
#include "landmesh/tiling/shard_plan.hpp"

namespace landmesh {

enum class TileRole : uint8_t {
  kOutside,  // another shard's tile that none of this shard's tiles touches
  kOwn,      // written by this shard
  kHalo,     // another shard's tile beside one of this shard's own
};

struct ShardScope {
  int shard = 0;
  std::vector<TileRole> roles;  // by tile index
  std::vector<char> edge;       // by tile index: an own tile with a neighbour of another shard
  int64_t ownTiles = 0;

  TileRole role(int64_t index) const { return roles[static_cast<std::size_t>(index)]; }
  bool owns(int64_t index) const { return role(index) == TileRole::kOwn; }
  bool isEdge(int64_t index) const { return edge[static_cast<std::size_t>(index)] != 0; }
};

ShardScope makeShardScope(const TilePlan& plan, const ShardPlan& shards, int shard);

// The tile indices shard `scope.shard` computes, in the order they are read:
// - own tiles not in `finished` (its earlier run's, --resume), own finished
//   tiles beside an unfinished own tile (it needs their seams), own
//   finished edge tiles whose seam image is not parked (`seamParked(index)`
//   false), and every own tile with `everyTile` (3D Tiles);
// - halo tiles beside an own tile that is written (not finished) or feeds
//   its parent (`everyTile`); an own tile computed for its seams only needs
//   no halo.
// Own edge tiles first, then the rest; each part row by row, or with
// `byColumns` column by column (as tilesToCompute orders a whole run).
std::vector<int64_t> shardTilesToCompute(const TilePlan& plan, const ShardScope& scope,
                                         const std::map<int64_t, TileResult>& finished, bool everyTile,
                                         bool byColumns, const std::function<bool(int64_t)>& seamParked);

}  // namespace landmesh
