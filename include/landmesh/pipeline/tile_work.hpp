// The messages that travel through the flow graph, one tile each. A tile's
// Status travels with it: a failed tile is forwarded (never dropped) so its
// limiter token is returned and its neighbours are not kept waiting.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/core/status.hpp"
#include "landmesh/core/vertical_error.hpp"
#include "landmesh/io/atomic_file.hpp"
#include "landmesh/lod/lod_parent.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/stitch/stitch_seam.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

// Sides of a tile, in the fixed order seams are applied.
enum Side : int { kWest = 0, kEast = 1, kNorth = 2, kSouth = 3 };

// Seconds spent in each stage for one tile (thread time).
struct StageSeconds {
  double read = 0, mesh = 0, simplify = 0, cut = 0, stitch = 0, texture = 0, write = 0;
  double globe = 0;  // 3D Tiles: each vertex through PROJ into its tile's frame (geo/globe_tile.hpp)
  StageSeconds& operator+=(const StageSeconds& o) {
    read += o.read, mesh += o.mesh, simplify += o.simplify, cut += o.cut, stitch += o.stitch, texture += o.texture,
        write += o.write, globe += o.globe;
    return *this;
  }
};

// 3D Tiles: where a tile's glb was put on the globe (geo/globe_tile.hpp),
// as tileset.json needs it.
struct GlobePlacement {
  bool placed = false;
  Vec3 frameOrigin;          // ECEF of the tile frame's origin; its axes are eastNorthUpAt(frameOrigin)
  bool hasBox = false;       // false: the tile has no vertex
  Vec3 lo, hi;               // the glb positions' extent in the frame, metres
  double positionError = 0;  // glbPositionError of those positions, metres
};

struct TileResult {
  TileKey key;
  Status status;
  int64_t trianglesIn = 0;   // grid triangles of the core (before simplification)
  int64_t trianglesOut = 0;  // written triangles
  VerticalError error;       // simplified + cut tile against its core's pixels
  double zmin = 0, zmax = 0; // height range of the written mesh (metres)
  int64_t filledPixels = 0;  // sampled pixels of the core filled by --fill-holes
  int64_t openPixels = 0;    // sampled pixels of the core left without a height (nodata)
  GlobePlacement globe;      // with 3D Tiles
  StageSeconds seconds;
  // Files written for the tile (name under DIR/tiles, checksum64 of bytes).
  std::vector<std::pair<std::string, uint64_t>> files;
  bool resumed = false;  // finished by an earlier run, not written again
  int64_t filesWritten = 0;  // of `files`, those this run wrote (--update leaves unchanged ones alone)
  // What --update compares (tile_hashes.hpp, update_plan.hpp): the tile's
  // inputs, its own seam sides, and the neighbours' sides it was stitched
  // with, by Side (0 where it has no neighbour). hashesKnown is false for a
  // record an earlier landmesh wrote without them.
  uint64_t inputHash = 0;
  std::array<uint64_t, 4> sideHashes{}, stitchedWith{};
  bool hashesKnown = true;
  // 3D Tiles (one-machine runs): checksum64 of the 3D Tiles piece this tile
  // gave its parent, as stored (0: none), and, for a parent, of its
  // children's pieces it was built from, by (row % 2) * 2 + col % 2.
  uint64_t pieceHash = 0;
  std::array<uint64_t, 4> childPieces{};
};

// A tile in the dense stages (holds a limiter token).
struct DenseTile {
  TileResult result;
  HeightGrid grid;
  TileMesh mesh;
  // A sharded run's halo tile whose seam sides its own shard parked: they
  // were read instead of computed (by Side), and the dense stages skip it.
  bool seamsRead = false;
  std::array<std::vector<SeamPoint>, 4> seams;
};

// A cut tile waiting for its neighbours: compressed mesh and its seam sides.
struct ParkedTile {
  TileResult result;
  std::vector<uint8_t> packedMesh;
  std::vector<uint8_t> packedGrid;  // the window's heights, to restore the error bound after stitching
  // Set when the packed bytes were spilled to this file (long wait, memory
  // budget reached); the vectors above are then empty.
  std::string spillPath;

  // Only its seam sides (read from the folder, not computed): it takes part
  // in its neighbours' seams and is not written.
  bool sidesOnly = false;

  std::size_t heldBytes() const { return packedMesh.size() + packedGrid.size(); }
  // Moves the packed bytes to `path` (kRuntime naming it on failure).
  Status spill(const std::string& path);
  // Brings spilled bytes back and removes the file (no-op if not spilled).
  Status unspill();
  std::array<std::vector<SeamPoint>, 4> sides;  // by Side; empty when no neighbour
};

// A tile whose seams are all merged: ready to be stitched and written.
struct WriteJob {
  std::shared_ptr<ParkedTile> tile;
  std::array<bool, 4> stitched{};               // seam merged with a live neighbour
  std::array<std::vector<Vec3>, 4> merged;      // the seam's final points, by Side
  std::array<uint64_t, 4> stitchedWith{};       // seamSideHash of the neighbour's side merged with, by Side
};

// 3D Tiles: a finished tile of level L on its way to its parent (level
// L + 1). `piece` is null when the tile failed (`status` says why).
struct LodChild {
  TileKey key;  // in level L's plan
  Status status;
  std::shared_ptr<const LodPiece> piece;
  uint64_t pieceHash = 0;  // checksum64 of its stored image (one-machine runs), else 0
};

// A parent whose children have all arrived.
struct LodJob {
  TileKey key;  // in level L + 1's plan
  std::vector<LodChild> children;
};

using DensePtr = std::shared_ptr<DenseTile>;
using ParkedPtr = std::shared_ptr<ParkedTile>;
using WritePtr = std::shared_ptr<WriteJob>;
using ResultPtr = std::shared_ptr<TileResult>;
using LodJobPtr = std::shared_ptr<LodJob>;

}  // namespace landmesh
