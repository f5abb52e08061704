// The synthetic town's scene model (private to src/synth): what is at a point.
// See town_scene.cpp for the model and its dimensions.
#pragma once

#include <cstdint>

#include "landmesh/synth/town_generator.hpp"
#include "town_hash.hpp"

namespace landmesh::synth {

// Finer than TownCover: the palette needs to tell parapets from roofs.
enum class Material : uint8_t {
  kGrass,      // gardens
  kParkGrass,  // park blocks
  kYard,       // paved yards around large buildings, courtyards
  kStreet,
  kLaneMark,
  kPavement,
  kFlatRoof,   // small flat-roofed houses
  kParapet,    // rims of flat roofs
  kRoofUnit,   // boxes on large roofs (plant rooms, ventilation)
  kBigRoof,    // large flat-roofed buildings
  kGableRoof,
  kHipRoof,
  kTree,
};

TownCover coverOf(Material m);

// The surface seen from above at one point.
struct TownSample {
  double height = 0.0;  // metres above sea level, before sensor noise and crown roughness
  double slopeX = 0.0;  // dz/dX, X east (dimensionless), for shading
  double slopeY = 0.0;  // dz/dY, Y north
  Material material = Material::kGrass;
  uint32_t variant = 0;  // random bits of the object (house, tree): its palette
};

// All derived constants of one TownOptions; cheap to build (a few hashes).
// Every result is a pure function of the arguments and the options.
class TownScene {
 private:
  struct Rect {
    double u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // metres in the town frame
    bool contains(double u, double v) const { return u >= u0 && u < u1 && v >= v0 && v < v1; }
  };
  struct StreetLine {
    int64_t index = INT64_MIN;  // INT64_MIN: an empty memo slot
    double centre = 0;          // metres along the axis
    double halfWidth = 0;       // metres
  };
  struct Span {  // the interval between street lines `index` and `index + 1`
    int64_t index = INT64_MIN;  // INT64_MIN: an empty memo slot
    StreetLine lo, hi;
  };
  enum class BlockKind : uint8_t { kPark, kLargeBuilding, kResidential };
  struct Block {
    int64_t i = INT64_MIN, j = INT64_MIN;  // span indices along u and v
    Rect rect;                             // inside the pavements
    uint64_t hash = 0;
    BlockKind kind = BlockKind::kPark;
    // Residential: rows of equal lots along the longer side.
    bool alongU = true;
    double length = 0, across = 0, rowDepth = 0, lotWidth = 0, perLotWidth = 0;  // perLotWidth = 1 / lotWidth
    int rows = 1;
    int64_t lots = 1;
    // Large building.
    Rect footprint, court, units[2];
    bool hasCourtyard = false;
    double eave = 0, unitHeight[2] = {0, 0}, base = 0;  // base: terrain at the footprint centre
    uint32_t variant = 0;
  };
  struct House {
    int64_t blockI = INT64_MIN, blockJ = INT64_MIN, lot = 0;  // memo key with row
    int row = 0;
    bool present = false;
    double p0 = 0, q0 = 0;        // footprint corner in the lot: along the block, from the street (m)
    double width = 0, depth = 0;  // footprint along p and q (m)
    Material roof = Material::kFlatRoof;
    double eave = 0;      // wall height (m)
    double tanPitch = 0;  // roof slope
    double base = 0;      // terrain at the footprint centre (m)
    uint32_t variant = 0;
  };
  struct Tree {
    int64_t ci = INT64_MIN, cj = INT64_MIN;  // tree cell
    double radius = 0, perRadius2 = 0, cu = 0, cv = 0, chance = 0, height = 0, halfCrown = 0;  // perRadius2 = 1 / r^2
    int present = -1;  // -1: not yet decided (needs the ground under the trunk)
    uint32_t variant = 0;
  };
  struct TerrainCell {  // heights at the corners of one terrain node cell
    int64_t ix = INT64_MIN, iy = INT64_MIN;
    double z00 = 0, z10 = 0, z01 = 0, z11 = 0;
  };
  struct HoleCells {
    int64_t cx = INT64_MIN, cy = INT64_MIN;  // centre of the 3 x 3 hole cells
    int count = 0;
    int64_t x[9], y[9], r2[9];  // disc centres and squared radii (pixels)
  };

 public:
  // Results of hashing that nearby pixels share: street lines, the block, the
  // house, the tree cell, noise lattice cells, hole discs. A cache only: its
  // state never changes a result. One per thread (e.g. per rendered row).
  class Memo {
    friend class TownScene;
    StreetLine lines[2][4];
    Span spans[2];
    Block block;
    House house;
    Tree tree;
    HoleCells holes;
    TerrainCell terrain;      // around the pixel
    TerrainCell baseTerrain;  // around the centre of a house or large building
    LatticeCell terrainLattice[3], grassFine, grassDry;
  };

  explicit TownScene(const TownOptions& options);

  // The scene at the centre of pixel (col, row).
  TownSample sample(int64_t col, int64_t row, Memo& memo) const;

  // Metres east / north of the raster's north-west corner to the pixel centre.
  double eastOf(int64_t col) const { return (static_cast<double>(col) + 0.5) * pixelSize_; }
  double northOf(int64_t row) const { return -(static_cast<double>(row) + 0.5) * pixelSize_; }

  // Random bits of one pixel: sensor noise, crown roughness, colour grain.
  uint64_t pixelHash(int64_t col, int64_t row) const { return hash2(pixelKey_, col, row); }
  // Sensor noise (metres, 2.5 cm standard deviation) from a pixel hash:
  // the sum of two uniforms, triangular on [-a, a] with deviation a / sqrt(6).
  static double sensorNoise(uint64_t pixelHash) {
    constexpr double kAmplitude = 0.025 * 2.449489742783178;
    const double t = static_cast<double>((pixelHash & 0xFFFF) + ((pixelHash >> 16) & 0xFFFF)) * (1.0 / 65535.0);
    return kAmplitude * (t - 1.0);
  }
  // Extra height (metres, +-0.25) of a tree crown pixel from a pixel hash.
  static double crownRoughness(uint64_t pixelHash) {
    return 0.5 * (static_cast<double>((pixelHash >> 32) & 0xFFFF) * (1.0 / 65535.0) - 0.5);
  }

  // True where the DSM has a nodata hole (discs of 1-6 pixels radius).
  bool isHole(int64_t col, int64_t row, Memo& memo) const;

  // Orthophoto texture of lawns at x east, y north (metres): a fine
  // variation in [-1, 1] (3 m) and dryness in [0, 1] (14 m patches).
  double lawnTexture(double x, double y, Memo& memo) const {
    return valueNoise(textureKey_[0], x * (1.0 / 3.0), y * (1.0 / 3.0), memo.grassFine);
  }
  double lawnDryness(double x, double y, Memo& memo) const {
    const double n = valueNoise(textureKey_[1], x * (1.0 / 14.0), y * (1.0 / 14.0), memo.grassDry);
    return n < 0.0 ? 0.0 : n;
  }

  // Ground height (metres) at x east, y north of the north-west corner;
  // `cell` is memo.terrain or memo.baseTerrain.
  double terrain(double x, double y, TerrainCell& cell, Memo& memo) const;
  // The terrain's noise itself, exact, at node (i, j) of the terrain grid.
  double terrainNode(int64_t i, int64_t j, Memo& memo) const;

 private:
  StreetLine streetLine(int axis, int64_t i, Memo& memo) const;
  Span spanAt(int axis, double x, Memo& memo) const;
  const Block& blockAt(const Span& su, const Span& sv, Memo& memo) const;
  void layOutLargeBuilding(Block* b, Memo& memo) const;
  const House& houseInLot(const Block& b, int row, int64_t lot, Memo& memo) const;
  TownSample groundAt(double u, double v, double terrainZ, Memo& memo) const;
  TownSample residentialAt(const Block& b, double u, double v, double terrainZ, Memo& memo) const;
  TownSample largeBuildingAt(const Block& b, double u, double v, double terrainZ) const;
  bool treeAt(double u, double v, double terrainZ, Memo& memo, TownSample* tree) const;

  // Town frame (u, v) <-> map frame (X east, Y north), metres.
  double toU(double x, double y) const { return cos_ * x + sin_ * y; }
  double toV(double x, double y) const { return -sin_ * x + cos_ * y; }
  double toX(double u, double v) const { return cos_ * u - sin_ * v; }
  double toY(double u, double v) const { return sin_ * u + cos_ * v; }
  // A height gradient in the town frame, turned into the map frame.
  void setSlope(TownSample* s, double du, double dv) const {
    s->slopeX = cos_ * du - sin_ * dv;
    s->slopeY = sin_ * du + cos_ * dv;
  }

  double pixelSize_;
  double cos_, sin_;  // rotation of the street grid
  uint64_t terrainKey_[3];
  uint64_t streetKey_[2];
  uint64_t blockKey_, treeKey_, pixelKey_, holeKey_, textureKey_[2];
  int64_t holeCell_ = 64;    // pixels
  double holeChance_ = 0.0;  // probability of a disc in a hole cell
};

}  // namespace landmesh::synth
