// The tile fuzzer's case: how fuzz bytes become a raster layout, heights and
// options, and the kernel chain with its invariant checks (see
// tile_fuzzer.cpp for the list). Header-only so that a minimised input can
// be replayed from anywhere (the fuzzer binary replays files given as
// arguments).
//
// Byte layout (read from the front; missing bytes read as 0):
//   0 W-1 (mod 80)   1 H-1 (mod 80)   2 tile size C-1 (mod 48)   3 s-1 (mod 3)
//   4 overlap (mod Cs/2+1)   5 pixel size (index)   6 flags
//   7 maxError (index)   8 ratio ((b+1)/256)   9 stitch epsilon (index)
//   10 colour weight   11 (unused)   12 height pattern
//   13 base height   14 height scale   15 invalid-pixel density (/255)
//   16 invalid blocks (mod 4), then 4 bytes per block (x, y, w, h)
//   then special pixel count (mod 16), 3 bytes each (index lo, hi, kind)
//   then 2 x 4 bytes: the seeds of the two tile orders
//   then the pixel stream (for the byte-driven height patterns).
// flags: bits 0-1 mode (0 grid only, 1 and 3 maxError, 2 ratio), bit 2
// colours, bit 3 no bulk stage, bit 4 plain heap, bit 5 the raster has a
// nodata value (-9999), bit 6 the bulk stage even on tiny windows, bit 7
// greedy insertion alone (SimplifyMethod::kGreedy; bit 4 wins).
#pragma once

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/core/raster_frame.hpp"
#include "landmesh/core/vertical_error.hpp"
#include "landmesh/cut/cut_to_core.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/lod/lod_parent.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/stitch/refine_vertical_error.hpp"
#include "landmesh/stitch/stitch_seam.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh::fuzz {

enum class Mode { kGridOnly, kMaxError, kRatio };
// Sides of a tile, in the order the pipeline applies seams.
enum Side : int { kWest = 0, kEast = 1, kNorth = 2, kSouth = 3 };

struct FuzzCase {
  int64_t W = 1, H = 1;
  TilingParams tiling;
  double pixel = 1.0;
  std::vector<float> original;  // W * H, row 0 north, as stored in the file
  bool hasNodata = false;
  float nodata = -9999.0f;
  Mode mode = Mode::kGridOnly;
  bool colors = false;
  SimplifyOptions simplify;
  StitchOptions stitch;
  uint32_t orderSeed[2] = {0, 0};
  int pattern = 0;
};

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint32_t u32() {
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= uint32_t{byte()} << (8 * k);
    return v;
  }
  size_t remaining() const { return size_ - std::min(pos_, size_); }
  const uint8_t* rest() const { return data_ + std::min(pos_, size_); }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

inline uint64_t mixHash(uint64_t a, uint64_t b) {
  uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x7F4A7C15ull) * 0xC2B2AE3D27D4EB4Full;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return h;
}

inline FuzzCase decodeFuzzCase(const uint8_t* data, size_t size) {
  ByteReader in(data, size);
  FuzzCase c;
  c.W = 1 + in.byte() % 80;
  c.H = 1 + in.byte() % 80;
  int64_t C = 1 + in.byte() % 48;
  const int64_t s = 1 + in.byte() % 3;
  const uint8_t overlapByte = in.byte();
  // At most 16 tiles: a larger C is a smaller layout of the same kind.
  auto tiles = [&](int64_t tile) {
    const int64_t cs = (tile + s - 1) / s;
    const int64_t ws = (c.W + s - 1) / s, hs = (c.H + s - 1) / s;
    return ((ws + cs - 1) / cs) * ((hs + cs - 1) / cs);
  };
  while (tiles(C) > 16) C *= 2;
  const int64_t Cs = (C + s - 1) / s;
  c.tiling = TilingParams{C, overlapByte % (Cs / 2 + 1), s};
  static constexpr double kPixels[] = {1.0, 0.5, 0.2, 0.3, 2.5, 0.1, 1e-3, 1e3};
  c.pixel = kPixels[in.byte() % 8];
  const uint8_t flags = in.byte();
  c.mode = (flags & 3) == 0 ? Mode::kGridOnly : (flags & 3) == 2 ? Mode::kRatio : Mode::kMaxError;
  c.colors = flags & 4;
  c.simplify.bulkStage = (flags & 8) ? BulkStage::kOff : (flags & 64) ? BulkStage::kAlways : BulkStage::kAuto;
  c.simplify.method = (flags & 16)    ? SimplifyMethod::kPlainHeap
                      : (flags & 128) ? SimplifyMethod::kGreedy
                                      : SimplifyMethod::kImproved;
  c.hasNodata = flags & 32;
  static constexpr double kMaxErrors[] = {0.5, 0.0, 1e-7, 1e-3, 0.05, 0.3, 2.0, 10.0, 1e3, 1e30, 1e-12, 0.5};
  c.simplify.maxError = kMaxErrors[in.byte() % 12];
  c.simplify.ratio = (c.mode == Mode::kRatio) ? (in.byte() + 1) / 256.0 : (in.byte(), 0.0);
  const double epsilons[] = {0.05, 0.0, 1e-6, 0.2, 0.5 * c.pixel, 1.5 * c.pixel, 1e3, 0.05};
  c.stitch.epsilon = epsilons[in.byte() % 8];
  static constexpr double kColorWeights[] = {1.0, 0.0, 10.0, 1e-3};
  c.simplify.colorWeight = kColorWeights[in.byte() % 4];
  in.byte();  // unused: the corpus keeps its layout
  c.pattern = in.byte() % 8;
  static constexpr double kBases[] = {0.0, 100.0, -50.0, 1e30, -1e30, 3e38, 1e-30, 8848.0};
  static constexpr double kScales[] = {1.0, 1e-7, 1e30, 10.0, 0.01, 1e6, 0.0, 1e-3};
  const double base = kBases[in.byte() % 8], scale = kScales[in.byte() % 8];
  const double invalidDensity = in.byte() / 255.0;
  struct Block {
    int64_t x, y, w, h;
  };
  std::vector<Block> blocks(in.byte() % 4);
  for (Block& b : blocks) b = {in.byte() % c.W, in.byte() % c.H, 1 + in.byte() % 8, 1 + in.byte() % 8};
  struct Special {
    int64_t index;
    uint8_t kind;
  };
  std::vector<Special> specials(in.byte() % 16);
  for (Special& sp : specials) {
    const int64_t lo = in.byte(), hi = in.byte();
    sp = {(lo | (hi << 8)) % (c.W * c.H), in.byte()};
  }
  c.orderSeed[0] = in.u32();
  c.orderSeed[1] = in.u32();
  const uint8_t* stream = in.rest();
  const size_t streamSize = in.remaining();
  auto streamAt = [&](int64_t k) -> double {
    return streamSize ? stream[static_cast<size_t>(k) % streamSize] : 0.0;
  };

  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  auto invalidValue = [&](uint64_t h) {
    switch (h % 4) {
      case 0: return nan;
      case 1: return inf;
      case 2: return -inf;
      default: return c.hasNodata ? c.nodata : nan;
    }
  };
  c.original.resize(static_cast<size_t>(c.W * c.H));
  for (int64_t r = 0; r < c.H; ++r)
    for (int64_t col = 0; col < c.W; ++col) {
      const int64_t k = r * c.W + col;
      double z = base;
      switch (c.pattern) {
        case 0: break;                                                  // constant tile
        case 1: z += scale * (0.3 * col - 0.7 * r); break;              // tilted plane
        case 2: z += scale * streamAt(k); break;                        // free bytes
        case 3:                                                         // boxes on a slope
          z += 0.05 * col + ((mixHash(col / 5, r / 5) % 3 == 0) ? scale * (3 + streamAt(col / 5 + r)) : 0.0);
          break;
        case 4: z += 1e-7 * streamAt(k) + 1e-7 * (col % 3); break;      // tiny steps
        case 5: z += ((streamAt(k) > 127) ? 1e30 : -1e30) * (scale != 0 ? 1.0 : 0.5); break;  // huge range
        case 6: z += (streamAt(k) / 255.0 - 0.5) * 1.0 * FLT_MAX; break;  // near float range
        default: z += scale * std::floor((col + r) / 4.0) + 1e-7 * streamAt(k); break;  // terraces
      }
      float v = static_cast<float>(z);
      if (!std::isfinite(z)) v = static_cast<float>(z > 0 ? FLT_MAX : -FLT_MAX);
      if (invalidDensity > 0 && (mixHash(k, 17) % 1000003) / 1000003.0 < invalidDensity * 0.5)
        v = invalidValue(mixHash(k, 5));
      c.original[static_cast<size_t>(k)] = v;
    }
  for (const Block& b : blocks)
    for (int64_t r = b.y; r < std::min(c.H, b.y + b.h); ++r)
      for (int64_t col = b.x; col < std::min(c.W, b.x + b.w); ++col)
        c.original[static_cast<size_t>(r * c.W + col)] = invalidValue(mixHash(r * c.W + col, 9));
  for (const Special& sp : specials) {
    static const float kSpecial[] = {nan, inf, -inf, 1e30f, -1e30f, FLT_MAX, -FLT_MAX, 1e-7f,
                                     0.0f, -9999.0f, FLT_MIN, 1e-38f, 65504.0f, -0.0f, 1e20f, 3.0f};
    c.original[static_cast<size_t>(sp.index)] = kSpecial[sp.kind % 16];
  }
  return c;
}

inline std::string describe(const FuzzCase& c) {
  std::ostringstream o;
  o.precision(17);
  o << "W=" << c.W << " H=" << c.H << " C=" << c.tiling.tileSize << " mu=" << c.tiling.overlap
    << " s=" << c.tiling.sampling << " pixel=" << c.pixel << " mode="
    << (c.mode == Mode::kGridOnly ? "grid" : c.mode == Mode::kRatio ? "ratio" : "maxError")
    << " maxError=" << c.simplify.maxError << " ratio=" << c.simplify.ratio << " epsilon=" << c.stitch.epsilon
    << " colors=" << c.colors << " colorWeight=" << c.simplify.colorWeight
    << " bulkStage=" << (c.simplify.bulkStage == BulkStage::kOff ? "off" : c.simplify.bulkStage == BulkStage::kAlways ? "always" : "auto")
    << " plainHeap=" << (c.simplify.method == SimplifyMethod::kPlainHeap)
    << " greedy=" << (c.simplify.method == SimplifyMethod::kGreedy) << " pattern=" << c.pattern
    << " nodata=" << (c.hasNodata ? std::to_string(c.nodata) : std::string("none"));
  return o.str();
}

// The sampled raster as TileReader::readHeights builds it: invalid values
// (non-finite, nodata) become NaN, then each s x s block is the mean of its
// valid pixels (NaN when it has none).
inline std::vector<float> sampledHeights(const FuzzCase& c, int64_t Ws, int64_t Hs) {
  const int64_t s = c.tiling.sampling;
  auto validValue = [&](float v) {
    return std::isfinite(v) && std::fabs(v) <= landmesh::kMaxValidHeight && !(c.hasNodata && v == c.nodata);
  };
  std::vector<float> out(static_cast<size_t>(Ws * Hs));
  for (int64_t j = 0; j < Hs; ++j)
    for (int64_t i = 0; i < Ws; ++i) {
      double sum = 0;
      int count = 0;
      for (int64_t r = j * s; r < std::min(c.H, (j + 1) * s); ++r)
        for (int64_t col = i * s; col < std::min(c.W, (i + 1) * s); ++col) {
          const float v = c.original[static_cast<size_t>(r * c.W + col)];
          if (validValue(v)) sum += v, ++count;
        }
      out[static_cast<size_t>(j * Ws + i)] =
          count ? static_cast<float>(sum / count) : std::numeric_limits<float>::quiet_NaN();
    }
  return out;
}

class Runner {
 public:
  explicit Runner(const FuzzCase& c) : c_(c) {}

  // Empty when every invariant holds, else what broke (stage, tile, detail).
  std::string run() {
    if (!makeTilePlan(c_.W, c_.H, c_.tiling, &plan_).isOk()) return "makeTilePlan rejected a valid layout";
    frame_ = RasterFrame{c_.W, c_.H, c_.tiling.sampling, c_.pixel, c_.pixel};
    z_ = sampledHeights(c_, plan_.Ws, plan_.Hs);
    const int64_t n = plan_.tileCount();
    tiles_.resize(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i)
      if (std::string f = prepareTile(i); !f.empty()) return f;
    // Merge in two fuzzed orders, as the pipeline's SeamBoard does: the
    // seams must not depend on it.
    std::vector<std::vector<Job>> jobsByOrder(2);
    for (int o = 0; o < 2; ++o)
      if (std::string f = mergeInOrder(c_.orderSeed[o], &jobsByOrder[static_cast<size_t>(o)]); !f.empty()) return f;
    for (int64_t i = 0; i < n; ++i) {
      const Job &a = jobsByOrder[0][static_cast<size_t>(i)], &b = jobsByOrder[1][static_cast<size_t>(i)];
      if (a.stitched != b.stitched || a.merged != b.merged) return "merged seams of tile " + name(i) + " depend on the order";
    }
    std::vector<TileMesh> finals(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i)
      if (std::string f = finishTile(i, jobsByOrder[0][static_cast<size_t>(i)], &finals[static_cast<size_t>(i)]);
          !f.empty())
        return f;
    std::vector<double> xs, ys;
    for (int64_t col = 1; col < plan_.Nw; ++col) xs.push_back(frame_.edgeX(col * plan_.Cs));
    for (int64_t r = 1; r < plan_.Nh; ++r) ys.push_back(frame_.edgeY(r * plan_.Cs));
    if (std::string f = checkWatertight(finals, xs, ys, "welded tiles"); !f.empty()) return f;
    if (std::string f = checkCoverage(finals, 2, "welded tiles"); !f.empty()) return f;
    return checkParents(finals);
  }

 private:
  struct Tile {
    HeightGrid grid;
    Rect core;
    CutSides sides;
    TileMesh cut;
    std::array<std::vector<SeamPoint>, 4> seamSides;  // by Side, from the pinned cut mesh
  };

  // A tile whose seams are all merged (SeamBoard's WriteJob).
  struct Job {
    bool released = false;
    std::array<bool, 4> stitched{};
    std::array<std::vector<Vec3>, 4> merged;  // by Side
  };

  static TileKey neighbour(TileKey k, int side) {
    switch (side) {
      case kWest: return {k.row, k.col - 1};
      case kEast: return {k.row, k.col + 1};
      case kNorth: return {k.row - 1, k.col};
      default: return {k.row + 1, k.col};
    }
  }
  bool hasNeighbour(TileKey k, int side) const {
    return side == kWest ? plan_.hasWest(k) : side == kEast ? plan_.hasEast(k) : side == kNorth ? plan_.hasNorth(k)
                                                                                                 : plan_.hasSouth(k);
  }

  // Tiles arrive in a shuffled order; a seam is merged (west/north side as
  // the reference) as soon as both its tiles are there, and a tile is
  // released once all its seams are merged. Every tile must be released
  // exactly once.
  std::string mergeInOrder(uint32_t seed, std::vector<Job>* jobs) const {
    const int64_t n = plan_.tileCount();
    std::vector<int64_t> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(seed);
    std::shuffle(order.begin(), order.end(), rng);
    jobs->assign(static_cast<size_t>(n), Job{});
    std::vector<bool> present(static_cast<size_t>(n), false);
    std::map<std::pair<int64_t, int>, std::vector<Vec3>> seams;  // (reference tile, vertical?) -> points
    for (int64_t i : order) {
      const TileKey k = plan_.keyOf(i);
      present[static_cast<size_t>(i)] = true;
      for (int s = 0; s < 4; ++s) {
        if (!hasNeighbour(k, s)) continue;
        const int64_t other = plan_.indexOf(neighbour(k, s));
        if (!present[static_cast<size_t>(other)]) continue;
        const bool selfIsReference = s == kEast || s == kSouth;
        const int64_t ref = selfIsReference ? i : other, moved = selfIsReference ? other : i;
        const bool vertical = s == kWest || s == kEast;
        seams[{ref, vertical}] = mergeSeam(tiles_[static_cast<size_t>(ref)].seamSides[vertical ? kEast : kSouth],
                                           tiles_[static_cast<size_t>(moved)].seamSides[vertical ? kWest : kNorth],
                                           c_.stitch);
      }
      std::vector<TileKey> candidates{k};
      for (int s = 0; s < 4; ++s)
        if (hasNeighbour(k, s)) candidates.push_back(neighbour(k, s));
      for (TileKey cand : candidates) {
        const int64_t ci = plan_.indexOf(cand);
        Job& job = (*jobs)[static_cast<size_t>(ci)];
        if (!present[static_cast<size_t>(ci)] || job.released) continue;
        bool ready = true;
        for (int s = 0; s < 4 && ready; ++s) {
          if (!hasNeighbour(cand, s)) continue;
          const bool vertical = s == kWest || s == kEast;
          const int64_t ref = (s == kWest || s == kNorth) ? plan_.indexOf(neighbour(cand, s)) : ci;
          auto it = seams.find({ref, vertical});
          if (it == seams.end()) ready = false;
          else job.merged[static_cast<size_t>(s)] = it->second, job.stitched[static_cast<size_t>(s)] = true;
        }
        job.released = ready;
      }
    }
    for (int64_t i = 0; i < n; ++i)
      if (!(*jobs)[static_cast<size_t>(i)].released) return "tile " + name(i) + " never had all its seams merged";
    return {};
  }

  std::string name(int64_t i) const { return plan_.keyOf(i).name(); }
  bool invalidAt(int64_t col, int64_t row) const { return std::isnan(z_[static_cast<size_t>(row * plan_.Ws + col)]); }

  HeightGrid gridOf(const PixelRect& w) const {
    HeightGrid g;
    g.width = static_cast<int>(w.width());
    g.height = static_cast<int>(w.height());
    for (int64_t col = w.x0; col < w.x1; ++col) g.xs.push_back(frame_.columnX(col));
    for (int64_t r = w.y0; r < w.y1; ++r) g.ys.push_back(frame_.rowY(r));
    for (int64_t r = w.y0; r < w.y1; ++r)
      for (int64_t col = w.x0; col < w.x1; ++col) {
        g.z.push_back(z_[static_cast<size_t>(r * plan_.Ws + col)]);
        if (c_.colors) {
          const uint64_t h = mixHash(col * 131 + r, 3);
          g.colors.push_back({(h & 255) / 255.0f, ((h >> 8) & 255) / 255.0f, ((h >> 16) & 255) / 255.0f});
        }
      }
    return g;
  }

  static std::string fmt(const Vec3& p) {
    std::ostringstream o;
    o.precision(17);
    o << "(" << p.x << ", " << p.y << ", " << p.z << ")";
    return o.str();
  }

  // Indices, orientation, finite positions, and no invalid pixel centre of
  // `grid` on or inside any triangle.
  std::string checkMesh(const TileMesh& m, const HeightGrid& grid, const std::string& where) const {
    if (m.hasColors() && m.colors.size() != m.positions.size()) return where + ": colours and positions differ in count";
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      const Tri& tri = m.triangles[t];
      for (uint32_t v : tri.v)
        if (v >= m.positions.size()) return where + ": triangle " + std::to_string(t) + " has an index out of range";
      const Vec3 &a = m.positions[tri.v[0]], &b = m.positions[tri.v[1]], &c = m.positions[tri.v[2]];
      for (const Vec3* p : {&a, &b, &c})
        if (!std::isfinite(p->x) || !std::isfinite(p->y) || !std::isfinite(p->z))
          return where + ": triangle " + std::to_string(t) + " has a non-finite vertex " + fmt(*p);
      if (!(orient2d(a, b, c) > 0))
        return where + ": triangle " + std::to_string(t) + " is clockwise or degenerate seen from above: " + fmt(a) +
               " " + fmt(b) + " " + fmt(c) + " orient2d=" + std::to_string(orient2d(a, b, c));
      const double x0 = std::min({a.x, b.x, c.x}), x1 = std::max({a.x, b.x, c.x});
      const double y0 = std::min({a.y, b.y, c.y}), y1 = std::max({a.y, b.y, c.y});
      // Columns with x0 <= xs[i] <= x1 (xs increasing), rows with y0 <= ys[j] <= y1 (ys decreasing).
      const int i0 = static_cast<int>(std::lower_bound(grid.xs.begin(), grid.xs.end(), x0) - grid.xs.begin());
      const int i1 = static_cast<int>(std::upper_bound(grid.xs.begin(), grid.xs.end(), x1) - grid.xs.begin());
      const int j0 = static_cast<int>(std::lower_bound(grid.ys.begin(), grid.ys.end(), y1, std::greater<>()) - grid.ys.begin());
      const int j1 = static_cast<int>(std::upper_bound(grid.ys.begin(), grid.ys.end(), y0, std::greater<>()) - grid.ys.begin());
      for (int j = j0; j < j1; ++j) {
        for (int i = i0; i < i1; ++i) {
          if (grid.valid(i, j)) continue;
          const Vec3 p{grid.xs[i], grid.ys[j], 0};
          if (orient2d(a, b, p) >= 0 && orient2d(b, c, p) >= 0 && orient2d(c, a, p) >= 0)
            return where + ": triangle " + std::to_string(t) + " " + fmt(a) + " " + fmt(b) + " " + fmt(c) +
                   " covers the invalid pixel centre " + fmt(p) + " (window col " + std::to_string(i) + ", row " +
                   std::to_string(j) + ")";
        }
      }
    }
    return {};
  }

  // How far a bound may be missed by rounding: interpolating heights of
  // magnitude Z in double is exact to a few ulps of Z only (2 ulps of
  // FLT_MAX are ~7e22 m), and nothing under a nanometre is seen in any
  // output (heights are written with 4 decimals; a parent refined at a
  // bound of 0 over heights of 1e-30 m kept an error of 1e-30 m).
  static double roundingOf(const std::vector<float>& heights) {
    double maxAbs = 0;
    for (float z : heights)
      if (!std::isnan(z)) maxAbs = std::max(maxAbs, std::fabs(static_cast<double>(z)));
    return std::max(64 * std::numeric_limits<double>::epsilon() * maxAbs, 1e-9);
  }

  std::string checkError(const TileMesh& m, const HeightGrid& g, const Rect& region, const std::string& where) const {
    const VerticalError e = measureVerticalError(m, g, region);
    const double rounding = roundingOf(g.z);
    if (e.max > c_.simplify.maxError + rounding) {
      std::ostringstream o;
      o.precision(17);
      o << where << ": vertical error " << e.max << " > maxError " << c_.simplify.maxError << " + rounding " << rounding;
      return o.str();
    }
    return {};
  }

  std::string prepareTile(int64_t i) {
    Tile& t = tiles_[static_cast<size_t>(i)];
    const TileKey k = plan_.keyOf(i);
    const std::string tn = "tile " + k.name();
    t.grid = gridOf(plan_.meshWindow(k));
    const PixelRect core = plan_.core(k);
    t.core = Rect{frame_.edgeX(core.x0), frame_.edgeY(core.y1), frame_.edgeX(core.x1), frame_.edgeY(core.y0)};
    t.sides = CutSides{plan_.hasWest(k), plan_.hasEast(k), plan_.hasNorth(k), plan_.hasSouth(k)};
    TileMesh mesh = buildGridMesh(t.grid);
    if (std::string f = checkMesh(mesh, t.grid, "buildGridMesh " + tn); !f.empty()) return f;
    if (c_.mode != Mode::kGridOnly) {
      SimplifyOptions o = c_.simplify;
      o.cutHoleCornersInside = t.core;  // as the pipeline
      o.ratioRegion = t.core;
      mesh = simplifyTile(t.grid, std::move(mesh), o);
      if (std::string f = checkMesh(mesh, t.grid, "simplifyTile " + tn); !f.empty()) return f;
      // The pipeline's entry point, which builds no grid mesh where it can.
      if (!(simplifyGrid(t.grid, o) == mesh)) return "simplifyGrid " + tn + ": differs from simplifyTile of the grid mesh";
      if (c_.mode == Mode::kMaxError) {
        const Rect all{t.grid.xs.front() - 1, t.grid.ys.back() - 1, t.grid.xs.back() + 1, t.grid.ys.front() + 1};
        if (std::string f = checkError(mesh, t.grid, all, "simplifyTile " + tn); !f.empty()) return f;
      }
    }
    const double pixel = c_.pixel * static_cast<double>(c_.tiling.sampling);
    t.cut = cutToCore(mesh, t.core, t.sides, kCutSnapPixels * pixel);
    if (std::string f = checkMesh(t.cut, t.grid, "cutToCore " + tn); !f.empty()) return f;
    pinSeamEnds(t.cut, t.grid, t.core, t.sides);
    if (std::string f = checkMesh(t.cut, t.grid, "pinSeamEnds " + tn); !f.empty()) return f;
    const bool has[4] = {t.sides.west, t.sides.east, t.sides.north, t.sides.south};
    for (int s = 0; s < 4; ++s)
      if (has[s]) t.seamSides[s] = extractSeamSide(t.cut, line(t, s));
    return {};
  }

  static SeamLine line(const Tile& t, int side) {
    switch (side) {
      case kWest: return {true, t.core.xmin};
      case kEast: return {true, t.core.xmax};
      case kNorth: return {false, t.core.ymax};
      default: return {false, t.core.ymin};
    }
  }

  std::string finishTile(int64_t i, const Job& job, TileMesh* out) const {
    const Tile& t = tiles_[static_cast<size_t>(i)];
    const std::string tn = "tile " + name(i);
    TileMesh m = t.cut;
    static const char* kSideNames[] = {"west", "east", "north", "south"};
    for (int s = 0; s < 4; ++s) {
      if (!job.stitched[s]) continue;
      applySeam(m, line(t, s), job.merged[s]);
      if (std::string f = checkMesh(m, t.grid, std::string("applySeam ") + kSideNames[s] + " " + tn); !f.empty())
        return f;
    }
    if (c_.mode == Mode::kMaxError) {
      // As the pipeline: only the triangles at the core's lines (the bound
      // checked below holds for the whole core only if the cut and the
      // stitching changed nothing else).
      const RefineStats st = refineToMaxError(m, t.grid, t.core, c_.simplify.maxError, true);
      if (std::string f = checkMesh(m, t.grid, "refineToMaxError " + tn); !f.empty()) return f;
      if (st.unfixable == 0)
        if (std::string f = checkError(m, t.grid, t.core, "refineToMaxError " + tn); !f.empty()) return f;
    }
    *out = std::move(m);
    return {};
  }

  // True when an invalid sampled pixel lies within 2 pixels of the segment's
  // bounding box.
  bool nearInvalid(const Vec3& a, const Vec3& b) const {
    const double px = c_.pixel * static_cast<double>(c_.tiling.sampling);
    const double x0 = std::min(a.x, b.x), x1 = std::max(a.x, b.x), y0 = std::min(a.y, b.y), y1 = std::max(a.y, b.y);
    const int64_t c0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor(x0 / px)) - 2);
    const int64_t c1 = std::min<int64_t>(plan_.Ws - 1, static_cast<int64_t>(std::floor(x1 / px)) + 2);
    const double top = frame_.heightMetres();
    const int64_t r0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor((top - y1) / px)) - 2);
    const int64_t r1 = std::min<int64_t>(plan_.Hs - 1, static_cast<int64_t>(std::floor((top - y0) / px)) + 2);
    for (int64_t r = r0; r <= r1; ++r)
      for (int64_t col = c0; col <= c1; ++col)
        if (invalidAt(col, r)) return true;
    return false;
  }

  // The 3D Tiles parents of the final tiles (level 1, as the pipeline makes
  // them): counter-clockwise, finite, within twice the bound of their level's
  // heights, watertight between them along their own seam lines, and
  // covering every cell at most once (exactly once away from nodata: hole
  // outlines may move by a level pixel).
  std::string checkParents(const std::vector<TileMesh>& finals) const {
    TilingParams t1 = c_.tiling;
    t1.sampling = c_.tiling.sampling * 2;
    t1.tileSize = plan_.Cs * t1.sampling;
    TilePlan p1;
    if (!makeTilePlan(c_.W, c_.H, t1, &p1).isOk()) return "makeTilePlan rejected the parent level";
    const RasterFrame f1{c_.W, c_.H, t1.sampling, c_.pixel, c_.pixel};
    std::vector<LodPiece> pieces;
    for (int64_t i = 0; i < plan_.tileCount(); ++i) {
      const TileKey k = plan_.keyOf(i);
      const PixelRect w = plan_.meshWindow(k);
      pieces.push_back(makeLodPiece(k, finals[static_cast<size_t>(i)], tiles_[static_cast<size_t>(i)].grid, w.x0, w.y0,
                                    plan_.core(k), tiles_[static_cast<size_t>(i)].core, nullptr, 0, 0));
    }
    const double bound = 2 * c_.simplify.maxError;
    std::vector<TileMesh> parents;
    for (int64_t pi = 0; pi < p1.tileCount(); ++pi) {
      const TileKey pk = p1.keyOf(pi);
      std::vector<const LodPiece*> children;
      for (const LodPiece& c : pieces)
        if (c.key.row / 2 == pk.row && c.key.col / 2 == pk.col) children.push_back(&c);
      LodParentSpec spec;
      spec.core = p1.core(pk);
      spec.coreGround = {f1.edgeX(spec.core.x0), f1.edgeY(spec.core.y1), f1.edgeX(spec.core.x1), f1.edgeY(spec.core.y0)};
      spec.west = p1.hasWest(pk), spec.east = p1.hasEast(pk), spec.north = p1.hasNorth(pk), spec.south = p1.hasSouth(pk);
      spec.maxError = bound;
      spec.simplify = c_.simplify;
      const LodParent parent = buildLodParent(children, spec);
      const std::string pn = "parent " + pk.name();
      for (const Tri& tri : parent.mesh.triangles) {
        const Vec3 &a = parent.mesh.positions[tri.v[0]], &b = parent.mesh.positions[tri.v[1]],
                   &c = parent.mesh.positions[tri.v[2]];
        if (!(orient2d(a, b, c) > 0)) return pn + ": a triangle is clockwise or degenerate: " + fmt(a) + " " + fmt(b) + " " + fmt(c);
      }
      if (parent.unfixable == 0) {
        const double rounding = roundingOf(parent.grid.z);
        if (parent.error.max > bound + rounding) {
          std::ostringstream o;
          o.precision(17);
          o << pn << ": vertical error " << parent.error.max << " > " << bound << " + rounding " << rounding;
          return o.str();
        }
      }
      parents.push_back(parent.mesh);
    }
    std::vector<double> xs, ys;
    for (int64_t col = 1; col < p1.Nw; ++col) xs.push_back(f1.edgeX(col * p1.Cs));
    for (int64_t r = 1; r < p1.Nh; ++r) ys.push_back(f1.edgeY(r * p1.Cs));
    if (std::string f = checkWatertight(parents, xs, ys, "parents"); !f.empty()) return f;
    return checkCoverage(parents, 4 * c_.tiling.sampling + 2, "parents");
  }

  std::string checkWatertight(const std::vector<TileMesh>& finals, const std::vector<double>& xs,
                              const std::vector<double>& ys, const std::string& what) const {
    using Key = std::tuple<double, double, double>;
    std::map<std::pair<Key, Key>, std::pair<int, int>> edges;  // (lower, upper) -> uses (lower->upper, upper->lower)
    for (const TileMesh& m : finals)
      for (const Tri& t : m.triangles)
        for (int e = 0; e < 3; ++e) {
          const Vec3 &a = m.positions[t.v[e]], &b = m.positions[t.v[(e + 1) % 3]];
          const Key ka{a.x, a.y, a.z}, kb{b.x, b.y, b.z};
          if (ka < kb) ++edges[{ka, kb}].first;
          else ++edges[{kb, ka}].second;
        }
    for (const auto& [edge, uses] : edges) {
      const Vec3 a{std::get<0>(edge.first), std::get<1>(edge.first), std::get<2>(edge.first)};
      const Vec3 b{std::get<0>(edge.second), std::get<1>(edge.second), std::get<2>(edge.second)};
      if (uses.first > 1 || uses.second > 1)
        return what + ": edge " + fmt(a) + "-" + fmt(b) + " used twice in the same direction (overlap)";
      const bool onSeam = (a.x == b.x && std::count(xs.begin(), xs.end(), a.x)) ||
                          (a.y == b.y && std::count(ys.begin(), ys.end(), a.y));
      if (!onSeam || (uses.first == 1 && uses.second == 1) || nearInvalid(a, b)) continue;
      return what + ": seam edge " + fmt(a) + "-" + fmt(b) + " has one side only (crack or T-junction)";
    }
    return {};
  }

  // Every sampled cell is probed at two points: covered at most once by the
  // union of the tiles, and exactly once when no invalid pixel is within 2
  // pixels of it.
  std::string checkCoverage(const std::vector<TileMesh>& finals, int64_t nearPixels, const std::string& what) const {
    const int64_t cw = plan_.Ws - 1, ch = plan_.Hs - 1;
    if (cw < 1 || ch < 1) return {};
    static const double kOff[2][2] = {{0.2 + 1e-3 * 1.4142135623730951, 0.3 + 1e-3 * 1.7320508075688772},
                                      {0.7 + 1e-3 * 2.2360679774997898, 0.65 + 1e-3 * 2.6457513110645907}};
    std::vector<int> count(static_cast<size_t>(cw * ch * 2), 0);
    auto probe = [&](int64_t col, int64_t r, int k) {
      const double xa = frame_.columnX(col), xb = frame_.columnX(col + 1);
      const double ya = frame_.rowY(r), yb = frame_.rowY(r + 1);
      return Vec3{xa + kOff[k][0] * (xb - xa), ya + kOff[k][1] * (yb - ya), 0};
    };
    const double px = c_.pixel * static_cast<double>(c_.tiling.sampling), top = frame_.heightMetres();
    const double x00 = frame_.columnX(0);
    for (const TileMesh& m : finals)
      for (const Tri& t : m.triangles) {
        const Vec3 &a = m.positions[t.v[0]], &b = m.positions[t.v[1]], &c = m.positions[t.v[2]];
        const int64_t c0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor((std::min({a.x, b.x, c.x}) - x00) / px)) - 1);
        const int64_t c1 = std::min<int64_t>(cw - 1, static_cast<int64_t>(std::floor((std::max({a.x, b.x, c.x}) - x00) / px)) + 1);
        const int64_t r0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor((top - std::max({a.y, b.y, c.y})) / px)) - 2);
        const int64_t r1 = std::min<int64_t>(ch - 1, static_cast<int64_t>(std::floor((top - std::min({a.y, b.y, c.y})) / px)) + 1);
        for (int64_t r = r0; r <= r1; ++r)
          for (int64_t col = c0; col <= c1; ++col)
            for (int k = 0; k < 2; ++k) {
              const Vec3 p = probe(col, r, k);
              if (orient2d(a, b, p) > 0 && orient2d(b, c, p) > 0 && orient2d(c, a, p) > 0)
                ++count[static_cast<size_t>((r * cw + col) * 2 + k)];
            }
      }
    for (int64_t r = 0; r < ch; ++r)
      for (int64_t col = 0; col < cw; ++col) {
        bool near = false;
        for (int64_t rr = std::max<int64_t>(0, r - nearPixels); rr <= std::min(plan_.Hs - 1, r + nearPixels + 1) && !near; ++rr)
          for (int64_t cc = std::max<int64_t>(0, col - nearPixels); cc <= std::min(plan_.Ws - 1, col + nearPixels + 1) && !near; ++cc)
            near = invalidAt(cc, rr);
        for (int k = 0; k < 2; ++k) {
          const int n = count[static_cast<size_t>((r * cw + col) * 2 + k)];
          if (n > 1 || (!near && n != 1))
            return what + ": sampled cell (col " + std::to_string(col) + ", row " + std::to_string(r) +
                   ") probe " + std::to_string(k) + " covered " + std::to_string(n) + " times";
        }
      }
    return {};
  }

  const FuzzCase& c_;
  TilePlan plan_;
  RasterFrame frame_;
  std::vector<float> z_;
  std::vector<Tile> tiles_;
};

inline std::string runFuzzCase(const FuzzCase& c) { return Runner(c).run(); }

}  // namespace landmesh::fuzz
