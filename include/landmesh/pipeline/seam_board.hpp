// SeamBoard: the seam-merge stage's state (step 5 in the flow graph).
//
// Tiles arrive cut, in any order. As soon as both tiles of a neighbour pair
// are present, their seam is merged (mergeSeam, west/north as reference).
// A tile is released for writing as soon as all its seams are merged. The
// merged seam depends only on the two tiles, so the output is the same for
// any arrival order. Not thread safe: the graph runs it in a serial node.
#pragma once

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "landmesh/pipeline/tile_work.hpp"

namespace landmesh {

class SeamBoard {
 public:
  SeamBoard(const TilePlan& plan, const StitchOptions& options) : plan_(plan), options_(options) {}

  // Takes a cut tile (failed or not) and returns the jobs (this tile's
  // and/or neighbours') that became ready, in tile index order.
  std::vector<WritePtr> add(ParkedPtr tile);

  // Declares a tile that will never arrive because an earlier run finished
  // it and none of its neighbours needs it (--resume): its seams count as
  // settled without stitching. Call before any add().
  void markAbsent(TileKey k) { absent_.insert(plan_.indexOf(k)); }

  // Calls f(ParkedTile&) for every tile held now, highest tile index first
  // (the ones that will wait longest).
  template <class F>
  void forEachHeldNewestFirst(F&& f) {
    std::vector<int64_t> order;
    for (auto& [index, entry] : tiles_) order.push_back(index);
    std::sort(order.rbegin(), order.rend());
    for (int64_t index : order) f(*tiles_.at(index).tile);
  }

  // Tiles held now, and the most ever held at once.
  std::size_t waiting() const { return tiles_.size(); }
  std::size_t maxWaiting() const { return maxWaiting_; }

 private:
  struct Seam {
    bool ready = false;
    bool stitched = false;  // both tiles alive
    std::vector<Vec3> points;
    uint64_t refSide = 0, movedSide = 0;  // seamSideHash of the two sides merged
    int consumers = 0;  // tiles that took it
  };
  struct Entry {
    ParkedPtr tile;
  };


  // Seam ids: 2 * index of the west/north tile, + 0 vertical, + 1 horizontal.
  int64_t seamId(TileKey k, Side side) const;
  bool hasNeighbour(TileKey k, Side side) const;
  TileKey neighbour(TileKey k, Side side) const;
  void mergeIfBothPresent(TileKey k, Side side);
  bool allSeamsReady(TileKey k) const;
  WritePtr release(TileKey k);

  TilePlan plan_;
  StitchOptions options_;
  std::unordered_map<int64_t, Entry> tiles_;  // by tile index, held until released
  std::unordered_map<int64_t, Seam> seams_;
  std::unordered_set<int64_t> absent_;
  std::size_t maxWaiting_ = 0;
};

}  // namespace landmesh
