// The synthetic town: a stand-in for 0.2 m aerial data of a Bavarian town.
//
// Scene model (all lengths in metres, X east and Y north of the raster's
// north-west corner; pixels only appear in the holes and the per-pixel noise):
//
// - Terrain: three octaves of value noise (wavelengths 1500, 420, 110 m,
//   amplitudes 14, 5, 1.2 m) around 480 m above sea level: rolling hills with
//   tens of metres of relief over kilometres, a few metres over a block;
//   sampled every 8 m and interpolated.
// - Street grid: in a town frame (u, v) turned by a seed-dependent angle
//   (within +-25 degrees) against the map, street centre lines run at constant
//   u every ~84 m and at constant v every ~62 m, each jittered by up to 15 % of
//   the spacing, each 6-12 m wide (mostly narrow). Streets lie 0.14 m below
//   the 2 m pavements (kerbs); streets 8 m or wider have a dashed centre line.
// - Blocks: the rectangles between streets, less the pavements. A block is a
//   park (8 %), one large flat-roofed building in a paved yard (14 %) or a
//   residential block (78 %). A point finds its block in O(1): the street line
//   just below it is one of three candidates.
// - Residential blocks: one or two rows of equal lots along the longer side,
//   each row facing its street; lot widths 13-24 m per block, so a point's lot
//   is one division. 90 % of lots hold a house: footprint 8-25 m along the
//   street (the lot less 1.2-3.5 m each side) by 8-16 m, set back 2.5-6 m, 1-3 storeys (eaves 3.2-9.6 m), roof gable
//   (42 %), hip (30 %) or flat with a low parapet (28 %); gable and hip ridges
//   run along the longer side, pitch 25-45 degrees, at most 20 m above the
//   house's base. Each house stands level on the terrain at its centre.
// - Large buildings: the block less 3-9 m margins, 8-18 m high, a 0.8 m
//   parapet, sometimes a courtyard, otherwise two rooftop units.
// - Trees: at most one per 11 m cell of the town frame, crown radius
//   1.5-5 m, 5-15 m tall, rounded (half-ellipsoid), in gardens (40 % of cells),
//   parks (75 %) and yards (10 %) according to the ground under the trunk; a
//   crown covers whatever is lower beneath it.
// - Per pixel: triangular sensor noise (2.5 cm standard deviation) everywhere,
//   +-0.25 m roughness on crowns; nodata holes are discs of 1-6 pixels radius,
//   one chance per hole cell (8-64 pixels, from holeFraction), in pixels.
//
// Speed: every value above is recomputed from hashes for each pixel, but the
// per-object results (street lines, block, house, tree, terrain nodes, noise
// lattice cells) go through TownScene::Memo, a cache of the last object of
// each kind, which neighbouring pixels share. A cache hit returns exactly what
// the computation would, so windows and threads still agree bit for bit.
#include "town_scene.hpp"

#include <algorithm>
#include <cmath>

namespace landmesh::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Salts: one independent hash family per purpose.
enum Salt : uint64_t {
  kSaltRotation = 1,
  kSaltTerrain = 2,  // 2, 3, 4: one per octave
  kSaltStreet = 5,   // 5, 6: one per axis
  kSaltBlock = 7,
  kSaltTree = 8,
  kSaltPixel = 9,
  kSaltHole = 10,
  kSaltTexture = 11,  // 11, 12
};

constexpr double kBaseLevel = 480.0;  // metres above sea level
struct Octave {
  double frequency, amplitude;  // 1 / wavelength (1/m), metres
};
constexpr Octave kTerrainOctaves[3] = {{1.0 / 1500.0, 14.0}, {1.0 / 420.0, 5.0}, {1.0 / 110.0, 1.2}};
// The noise is evaluated on nodes this far apart (m) and interpolated
// bilinearly: less than 5 mm from the exact noise, four times cheaper.
constexpr double kTerrainNodeSpacing = 8.0;

constexpr double kMaxGridRotationDeg = 25.0;
constexpr double kStreetSpacing[2] = {84.0, 62.0};  // mean distance of street lines along u, v
constexpr double kStreetJitter = 0.15;              // of the spacing, either way
constexpr double kMinStreetWidth = 6.0, kMaxStreetWidth = 12.0;
constexpr double kPavementWidth = 2.0;
constexpr double kKerbHeight = 0.14;
constexpr double kLaneMarkMinHalfWidth = 4.0;  // streets of 8 m and more
constexpr double kLaneMarkHalfWidth = 0.12;
constexpr double kDashLength = 3.0, kDashPeriod = 9.0;

constexpr double kParkShare = 0.08, kLargeBuildingShare = 0.14;
constexpr double kMinLotWidth = 13.0, kMaxLotWidth = 24.0;
constexpr double kTwoRowsFrom = 26.0;  // block depth (m) from which lots face both streets
constexpr double kHouseShare = 0.9;
constexpr double kMinFootprint = 8.0, kMaxFootprint = 25.0, kMaxHouseDepth = 16.0;
constexpr double kMaxRoofTop = 20.0;  // metres above the house's base
constexpr double kSmallParapetWidth = 0.3, kSmallParapetHeight = 0.25;
constexpr double kBigParapetWidth = 0.5, kBigParapetHeight = 0.8;

constexpr double kTreeCell = 11.0;
constexpr double kMinCrownRadius = 1.5, kMaxCrownRadius = 5.0;
constexpr double kMinTreeHeight = 5.0, kMaxTreeHeight = 15.0;
constexpr double kGardenTreeShare = 0.4, kParkTreeShare = 0.75, kYardTreeShare = 0.1;  // of tree cells

// Mean pixel count of a hole disc (x^2 + y^2 <= r^2) over radii 1..6.
constexpr double kMeanHoleArea = (5.0 + 13.0 + 29.0 + 49.0 + 81.0 + 113.0) / 6.0;
constexpr int64_t kMaxHoleRadius = 6;
constexpr int64_t kMinHoleCell = 8, kMaxHoleCell = 64;  // pixels; a disc (radius < 8) only reaches the next cells

double positiveMod(double x, double m) { return x - m * std::floor(x / m); }

TownSample flatSurface(double height, Material material, uint32_t variant = 0) {
  TownSample s;
  s.height = height;
  s.material = material;
  s.variant = variant;
  return s;
}

}  // namespace

TownCover coverOf(Material m) {
  switch (m) {
    case Material::kStreet:
    case Material::kLaneMark: return TownCover::kStreet;
    case Material::kPavement: return TownCover::kPavement;
    case Material::kFlatRoof:
    case Material::kParapet:
    case Material::kRoofUnit:
    case Material::kBigRoof: return TownCover::kFlatRoof;
    case Material::kGableRoof: return TownCover::kGableRoof;
    case Material::kHipRoof: return TownCover::kHipRoof;
    case Material::kTree: return TownCover::kTree;
    case Material::kGrass:
    case Material::kParkGrass:
    case Material::kYard: break;
  }
  return TownCover::kGround;
}

TownScene::TownScene(const TownOptions& options) : pixelSize_(options.pixelSize) {
  const uint64_t seed = options.seed;
  const double angle = (2.0 * unit(saltedKey(seed, kSaltRotation)) - 1.0) * kMaxGridRotationDeg * kPi / 180.0;
  cos_ = std::cos(angle);
  sin_ = std::sin(angle);
  for (int k = 0; k < 3; ++k) terrainKey_[k] = saltedKey(seed, kSaltTerrain + k);
  for (int k = 0; k < 2; ++k) streetKey_[k] = saltedKey(seed, kSaltStreet + k);
  for (int k = 0; k < 2; ++k) textureKey_[k] = saltedKey(seed, kSaltTexture + k);
  blockKey_ = saltedKey(seed, kSaltBlock);
  treeKey_ = saltedKey(seed, kSaltTree);
  pixelKey_ = saltedKey(seed, kSaltPixel);
  holeKey_ = saltedKey(seed, kSaltHole);

  // Discs of mean area A placed with density lambda per pixel cover about
  // 1 - exp(-lambda A) of the plane; one chance per cell of holeCell^2 pixels.
  const double fraction = std::clamp(options.holeFraction, 0.0, 0.5);  // NaN -> no holes
  if (fraction > 0.0) {
    const double lambda = -std::log1p(-fraction) / kMeanHoleArea;
    holeCell_ = std::clamp<int64_t>(static_cast<int64_t>(1.0 / std::sqrt(lambda)), kMinHoleCell, kMaxHoleCell);
    holeChance_ = std::min(1.0, lambda * static_cast<double>(holeCell_ * holeCell_));
  }
}

double TownScene::terrainNode(int64_t i, int64_t j, Memo& memo) const {
  const double x = static_cast<double>(i) * kTerrainNodeSpacing, y = static_cast<double>(j) * kTerrainNodeSpacing;
  double z = kBaseLevel;
  for (int k = 0; k < 3; ++k) {
    const Octave& o = kTerrainOctaves[k];
    z += o.amplitude * valueNoise(terrainKey_[k], x * o.frequency, y * o.frequency, memo.terrainLattice[k]);
  }
  return z;
}

double TownScene::terrain(double x, double y, TerrainCell& c, Memo& memo) const {
  const double gx = x * (1.0 / kTerrainNodeSpacing), gy = y * (1.0 / kTerrainNodeSpacing);
  const int64_t ix = floorToInt(gx), iy = floorToInt(gy);
  if (c.ix != ix || c.iy != iy) {
    const bool stepEast = c.iy == iy && c.ix + 1 == ix;  // rows run east: the shared edge is known
    c.z00 = stepEast ? c.z10 : terrainNode(ix, iy, memo);
    c.z01 = stepEast ? c.z11 : terrainNode(ix, iy + 1, memo);
    c.z10 = terrainNode(ix + 1, iy, memo);
    c.z11 = terrainNode(ix + 1, iy + 1, memo);
    c.ix = ix;
    c.iy = iy;
  }
  const double tx = gx - static_cast<double>(ix), ty = gy - static_cast<double>(iy);
  const double top = c.z00 + (c.z10 - c.z00) * tx, bottom = c.z01 + (c.z11 - c.z01) * tx;
  return top + (bottom - top) * ty;
}

TownScene::StreetLine TownScene::streetLine(int axis, int64_t i, Memo& memo) const {
  StreetLine& slot = memo.lines[axis][static_cast<uint64_t>(i) & 3];
  if (slot.index == i) return slot;
  Draws d(hash2(streetKey_[axis], i, 0));
  slot.index = i;
  slot.centre = kStreetSpacing[axis] * (static_cast<double>(i) + kStreetJitter * (2.0 * d.next() - 1.0));
  const double r = d.next();  // squared: mostly narrow residential streets
  slot.halfWidth = 0.5 * (kMinStreetWidth + (kMaxStreetWidth - kMinStreetWidth) * r * r);
  return slot;
}

TownScene::Span TownScene::spanAt(int axis, double x, Memo& memo) const {
  Span& last = memo.spans[axis];
  if (last.index != INT64_MIN && x >= last.lo.centre && x < last.hi.centre) return last;
  // Line k lies within 15 % of the spacing of k * spacing, so the line just
  // below x is k - 1, k or k + 1.
  const int64_t k = floorToInt(x * (1.0 / kStreetSpacing[axis]));
  const StreetLine a = streetLine(axis, k, memo);
  if (x < a.centre) {
    last = {k - 1, streetLine(axis, k - 1, memo), a};
  } else {
    const StreetLine b = streetLine(axis, k + 1, memo);
    last = x >= b.centre ? Span{k + 1, b, streetLine(axis, k + 2, memo)} : Span{k, a, b};
  }
  return last;
}

const TownScene::Block& TownScene::blockAt(const Span& su, const Span& sv, Memo& memo) const {
  Block& b = memo.block;
  if (b.i == su.index && b.j == sv.index) return b;
  b = Block{};
  b.i = su.index;
  b.j = sv.index;
  b.rect = {su.lo.centre + su.lo.halfWidth + kPavementWidth, su.hi.centre - su.hi.halfWidth - kPavementWidth,
            sv.lo.centre + sv.lo.halfWidth + kPavementWidth, sv.hi.centre - sv.hi.halfWidth - kPavementWidth};
  b.hash = hash2(blockKey_, su.index, sv.index);
  Draws d(b.hash);
  const double kind = d.next();
  b.kind = kind < kParkShare                       ? BlockKind::kPark
           : kind < kParkShare + kLargeBuildingShare ? BlockKind::kLargeBuilding
                                                   : BlockKind::kResidential;
  if (b.kind == BlockKind::kLargeBuilding) {
    layOutLargeBuilding(&b, memo);
  } else if (b.kind == BlockKind::kResidential) {
    const double du = b.rect.u1 - b.rect.u0, dv = b.rect.v1 - b.rect.v0;
    b.alongU = du >= dv;
    b.length = b.alongU ? du : dv;
    b.across = b.alongU ? dv : du;
    b.rows = b.across >= kTwoRowsFrom ? 2 : 1;
    b.rowDepth = b.across / b.rows;
    b.lots = std::max<int64_t>(1, std::llround(b.length / d.between(kMinLotWidth, kMaxLotWidth)));
    b.lotWidth = b.length / static_cast<double>(b.lots);
    b.perLotWidth = 1.0 / b.lotWidth;
  }
  return b;
}

void TownScene::layOutLargeBuilding(Block* b, Memo& memo) const {
  Draws d(mix64(b->hash ^ 0x5BD1E9955BD1E995ull));
  const Rect& r = b->rect;
  Rect& f = b->footprint;
  f = {r.u0 + d.between(3.0, 9.0), r.u1 - d.between(3.0, 9.0), r.v0 + d.between(3.0, 9.0), r.v1 - d.between(3.0, 9.0)};
  b->eave = d.between(8.0, 18.0);
  const double wing = d.between(11.0, 15.0);
  b->hasCourtyard = d.next() < 0.5 && std::min(f.u1 - f.u0, f.v1 - f.v0) >= 2.0 * wing + 10.0;
  b->court = {f.u0 + wing, f.u1 - wing, f.v0 + wing, f.v1 - wing};
  for (int k = 0; k < 2; ++k) {  // rooftop units, only without a courtyard
    const double su = d.between(3.0, 7.0), sv = d.between(3.0, 7.0);
    b->unitHeight[k] = d.between(1.5, 3.0);
    const double u0 = f.u0 + 2.0 + d.next() * std::max(0.0, f.u1 - f.u0 - su - 4.0);
    const double v0 = f.v0 + 2.0 + d.next() * std::max(0.0, f.v1 - f.v0 - sv - 4.0);
    b->units[k] = {u0, u0 + su, v0, v0 + sv};
  }
  b->variant = static_cast<uint32_t>(d.bits());
  const double cu = 0.5 * (f.u0 + f.u1), cv = 0.5 * (f.v0 + f.v1);
  b->base = terrain(toX(cu, cv), toY(cu, cv), memo.baseTerrain, memo);
}

TownSample TownScene::groundAt(double u, double v, double terrainZ, Memo& memo) const {
  const Span su = spanAt(0, u, memo), sv = spanAt(1, v, memo);
  const StreetLine& nu = (u - su.lo.centre < su.hi.centre - u) ? su.lo : su.hi;  // nearest line of constant u
  const StreetLine& nv = (v - sv.lo.centre < sv.hi.centre - v) ? sv.lo : sv.hi;
  const double du = std::abs(u - nu.centre), dv = std::abs(v - nv.centre);
  const bool onU = du < nu.halfWidth, onV = dv < nv.halfWidth;
  if (onU || onV) {
    TownSample s = flatSurface(terrainZ - kKerbHeight, Material::kStreet);
    if (onU != onV) {  // no centre line across junctions
      const StreetLine& line = onU ? nu : nv;
      const double offCentre = onU ? du : dv;
      const double along = onU ? v : u;
      if (line.halfWidth >= kLaneMarkMinHalfWidth && offCentre < kLaneMarkHalfWidth &&
          positiveMod(along, kDashPeriod) < kDashLength) {
        s.material = Material::kLaneMark;
      }
    }
    return s;
  }
  const Block& block = blockAt(su, sv, memo);
  if (!block.rect.contains(u, v)) return flatSurface(terrainZ, Material::kPavement);
  switch (block.kind) {
    case BlockKind::kPark: return flatSurface(terrainZ, Material::kParkGrass);
    case BlockKind::kLargeBuilding: return largeBuildingAt(block, u, v, terrainZ);
    case BlockKind::kResidential: break;
  }
  return residentialAt(block, u, v, terrainZ, memo);
}

const TownScene::House& TownScene::houseInLot(const Block& b, int row, int64_t lot, Memo& memo) const {
  House& h = memo.house;
  if (h.blockI == b.i && h.blockJ == b.j && h.row == row && h.lot == lot) return h;
  h = House{};
  h.blockI = b.i;
  h.blockJ = b.j;
  h.row = row;
  h.lot = lot;
  Draws d(hash2(b.hash, row, lot));
  if (d.next() >= kHouseShare) return h;  // an empty lot: all garden

  // Footprint along the street: side gaps of 1.2-3.5 m, at most 25 m wide.
  double gapA = d.between(1.2, 3.5);
  const double gapB = d.between(1.2, 3.5);
  h.width = std::min(kMaxFootprint, b.lotWidth - gapA - gapB);
  if (h.width < kMinFootprint) {
    gapA = 1.0;
    h.width = b.lotWidth - 2.0;
    if (h.width < kMinFootprint - 0.5) return h;
  }
  h.p0 = gapA + 0.5 * std::max(0.0, b.lotWidth - gapA - gapB - h.width);

  // Depth from the street: set back 2.5-6 m, 1.5 m of garden behind at least.
  double setback = d.between(2.5, 6.0);
  double maxDepth = std::min(kMaxHouseDepth, b.rowDepth - setback - 1.5);
  if (maxDepth < kMinFootprint) {
    setback = std::max(1.0, b.rowDepth - kMinFootprint - 1.5);
    maxDepth = std::min(kMaxHouseDepth, b.rowDepth - setback - 1.5);
    if (maxDepth < kMinFootprint - 1.0) return h;
  }
  h.q0 = setback;
  h.depth = d.between(std::min(kMinFootprint, maxDepth), maxDepth);

  const double roofKind = d.next();
  h.roof = roofKind < 0.42 ? Material::kGableRoof : roofKind < 0.72 ? Material::kHipRoof : Material::kFlatRoof;
  const int storeys = 1 + static_cast<int>(3.0 * d.next());
  h.eave = 0.3 + 2.9 * storeys + d.between(0.0, 0.6);
  const double halfShort = 0.5 * std::min(h.width, h.depth);
  h.tanPitch = std::tan(d.between(25.0, 45.0) * kPi / 180.0);
  if (h.roof != Material::kFlatRoof && h.eave + h.tanPitch * halfShort > kMaxRoofTop) {
    h.tanPitch = (kMaxRoofTop - h.eave) / halfShort;
  }
  h.variant = static_cast<uint32_t>(d.bits());

  // The house stands level on the terrain at its centre.
  const double ca = static_cast<double>(lot) * b.lotWidth + h.p0 + 0.5 * h.width;
  const double cd = h.q0 + 0.5 * h.depth;
  const double cc = row == 0 ? cd : b.across - cd;
  const double cu = b.alongU ? b.rect.u0 + ca : b.rect.u0 + cc, cv = b.alongU ? b.rect.v0 + cc : b.rect.v0 + ca;
  h.base = terrain(toX(cu, cv), toY(cu, cv), memo.baseTerrain, memo);
  h.present = true;
  return h;
}

TownSample TownScene::residentialAt(const Block& b, double u, double v, double terrainZ, Memo& memo) const {
  // Block-local frame: a along the longer side, c across it (metres).
  const double a = b.alongU ? u - b.rect.u0 : v - b.rect.v0;
  const double c = b.alongU ? v - b.rect.v0 : u - b.rect.u0;
  const int row = c < b.rowDepth ? 0 : 1;
  const double d = row == 0 ? c : b.across - c;  // from the row's street side
  const int64_t lot = std::clamp<int64_t>(floorToInt(a * b.perLotWidth), 0, b.lots - 1);
  const House& house = houseInLot(b, row, lot, memo);
  if (!house.present) return flatSurface(terrainZ, Material::kGrass);
  const double p = a - static_cast<double>(lot) * b.lotWidth - house.p0;  // footprint-local (metres)
  const double q = d - house.q0;
  if (p < 0.0 || p >= house.width || q < 0.0 || q >= house.depth) return flatSurface(terrainZ, Material::kGrass);

  // Roof height above the eave and its gradient along p and q.
  const double toP = std::min(p, house.width - p), toQ = std::min(q, house.depth - q);
  double roof = 0.0, gp = 0.0, gq = 0.0;
  Material material = house.roof;
  if (house.roof == Material::kFlatRoof) {
    if (std::min(toP, toQ) < kSmallParapetWidth) {
      roof = kSmallParapetHeight;
      material = Material::kParapet;
    }
  } else {
    // Gable: planes fall towards both long sides. Hip: also towards the short
    // sides, each plane towards its nearest edge, so the ridge is w - d long.
    const bool ridgeAlongP = house.width >= house.depth;
    const bool towardsQ = house.roof == Material::kGableRoof ? ridgeAlongP : toQ <= toP;
    if (towardsQ) {
      roof = house.tanPitch * toQ;
      gq = q < 0.5 * house.depth ? house.tanPitch : -house.tanPitch;
    } else {
      roof = house.tanPitch * toP;
      gp = p < 0.5 * house.width ? house.tanPitch : -house.tanPitch;
    }
  }
  TownSample s = flatSurface(house.base + house.eave + roof, material, house.variant);
  const double ga = gp, gc = row == 0 ? gq : -gq;
  setSlope(&s, b.alongU ? ga : gc, b.alongU ? gc : ga);
  return s;
}

TownSample TownScene::largeBuildingAt(const Block& b, double u, double v, double terrainZ) const {
  const Rect& f = b.footprint;
  if (!f.contains(u, v) || (b.hasCourtyard && b.court.contains(u, v))) return flatSurface(terrainZ, Material::kYard);
  TownSample s = flatSurface(b.base + b.eave, Material::kBigRoof, b.variant);
  double toEdge = std::min({u - f.u0, f.u1 - u, v - f.v0, f.v1 - v});
  if (b.hasCourtyard) {
    toEdge = std::min(toEdge, std::max({b.court.u0 - u, u - b.court.u1, b.court.v0 - v, v - b.court.v1}));
  }
  if (toEdge < kBigParapetWidth) {
    s.height += kBigParapetHeight;
    s.material = Material::kParapet;
    return s;
  }
  if (!b.hasCourtyard) {
    for (int k = 0; k < 2; ++k) {
      if (b.units[k].contains(u, v)) {
        s.height += b.unitHeight[k];
        s.material = Material::kRoofUnit;
        return s;
      }
    }
  }
  return s;
}

bool TownScene::treeAt(double u, double v, double terrainZ, Memo& memo, TownSample* out) const {
  const int64_t ci = floorToInt(u * (1.0 / kTreeCell)), cj = floorToInt(v * (1.0 / kTreeCell));
  Tree& t = memo.tree;
  if (t.ci != ci || t.cj != cj) {
    Draws d(hash2(treeKey_, ci, cj));
    t.ci = ci;
    t.cj = cj;
    const double r01 = d.next();
    t.radius = kMinCrownRadius + (kMaxCrownRadius - kMinCrownRadius) * r01 * std::sqrt(r01);
    t.perRadius2 = 1.0 / (t.radius * t.radius);
    // The crown stays inside its cell, so a point looks at one cell only.
    t.cu = static_cast<double>(ci) * kTreeCell + t.radius + (kTreeCell - 2.0 * t.radius) * d.next();
    t.cv = static_cast<double>(cj) * kTreeCell + t.radius + (kTreeCell - 2.0 * t.radius) * d.next();
    t.chance = d.next();
    t.height = std::clamp(3.5 + 2.1 * t.radius + d.between(0.0, 3.0), kMinTreeHeight, kMaxTreeHeight);
    t.halfCrown = std::min(t.radius * d.between(0.7, 1.1), t.height - 2.0);  // vertical semi-axis
    t.variant = static_cast<uint32_t>(d.bits());
    t.present = -1;
  }
  const double du = u - t.cu, dv = v - t.cv;
  const double rr = (du * du + dv * dv) * t.perRadius2;
  if (rr >= 1.0) return false;
  if (t.present < 0) {
    // Decided by the ground under the trunk (only now: it costs a lookup).
    double share = 0.0;
    switch (groundAt(t.cu, t.cv, terrainZ, memo).material) {
      case Material::kGrass: share = kGardenTreeShare; break;
      case Material::kParkGrass: share = kParkTreeShare; break;
      case Material::kYard: share = kYardTreeShare; break;
      default: break;
    }
    t.present = t.chance < share ? 1 : 0;
  }
  if (!t.present) return false;

  const double s = std::sqrt(1.0 - rr);
  *out = flatSurface(terrainZ + t.height - t.halfCrown + t.halfCrown * s, Material::kTree, t.variant);
  const double steep = t.halfCrown * t.perRadius2 / std::max(s, 0.2);
  setSlope(out, -steep * du, -steep * dv);
  return true;
}

TownSample TownScene::sample(int64_t col, int64_t row, Memo& memo) const {
  const double x = eastOf(col), y = northOf(row);
  const double u = toU(x, y), v = toV(x, y);
  const double z = terrain(x, y, memo.terrain, memo);
  TownSample s = groundAt(u, v, z, memo);
  TownSample tree;
  if (treeAt(u, v, z, memo, &tree) && tree.height > s.height) s = tree;
  return s;
}

bool TownScene::isHole(int64_t col, int64_t row, Memo& memo) const {
  if (holeChance_ <= 0.0) return false;
  const int64_t cx = floorDiv(col, holeCell_), cy = floorDiv(row, holeCell_);
  HoleCells& m = memo.holes;
  if (m.cx != cx || m.cy != cy) {
    // The discs of the 3 x 3 cells around: a disc never reaches further.
    m.cx = cx;
    m.cy = cy;
    m.count = 0;
    for (int64_t j = cy - 1; j <= cy + 1; ++j) {
      for (int64_t i = cx - 1; i <= cx + 1; ++i) {
        const uint64_t h = hash2(holeKey_, i, j);
        if (unit(h) >= holeChance_) continue;
        const uint64_t g = mix64(h);
        const int64_t radius = 1 + static_cast<int64_t>(g % kMaxHoleRadius);
        m.x[m.count] = i * holeCell_ + static_cast<int64_t>((g >> 8) % static_cast<uint64_t>(holeCell_));
        m.y[m.count] = j * holeCell_ + static_cast<int64_t>((g >> 24) % static_cast<uint64_t>(holeCell_));
        m.r2[m.count] = radius * radius;
        ++m.count;
      }
    }
  }
  for (int k = 0; k < m.count; ++k) {
    const int64_t dx = col - m.x[k], dy = row - m.y[k];
    if (dx * dx + dy * dy <= m.r2[k]) return true;
  }
  return false;
}

}  // namespace landmesh::synth
