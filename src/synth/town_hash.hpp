// Integer hashing and value noise for the synthetic town (private to src/synth).
//
// Every random choice of the scene is a hash of integer keys (a cell, a block,
// a lot, a pixel) and the seed, never a stateful generator, so any pixel can
// be computed alone and gives the same value on every thread and in every
// window. The mixer is the SplitMix64 finaliser (Steele, Lea, Flood 2014).
#pragma once

#include <cstdint>

namespace landmesh::synth {

inline uint64_t mix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A key for one purpose ("salt") of one scene: hashes under different salts
// are independent.
inline uint64_t saltedKey(uint64_t seed, uint64_t salt) { return mix64(mix64(seed) ^ (salt * 0xD6E8FEB86659FD93ull)); }

// Hash of two integer coordinates under a salted key.
inline uint64_t hash2(uint64_t key, int64_t a, int64_t b) {
  return mix64(key + static_cast<uint64_t>(a) * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(b) * 0xC2B2AE3D27D4EB4Full);
}

// Uniform in [0, 1) from the top 53 bits.
inline double unit(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// A stream of independent uniform draws derived from one hash: the k-th draw
// depends only on (hash, k), so records with many fields stay pure.
class Draws {
 public:
  explicit Draws(uint64_t h) : base_(h) {}
  double next() { return unit(mix64(base_ + 0x632BE59BD9B4E019ull * ++k_)); }
  double between(double lo, double hi) { return lo + (hi - lo) * next(); }
  uint64_t bits() { return mix64(base_ + 0x632BE59BD9B4E019ull * ++k_); }

 private:
  uint64_t base_;
  uint64_t k_ = 0;
};

// floor(x) as an integer, for |x| < 2^62. Without SSE4.1 std::floor is a
// libm call, and the scene floors a dozen times per pixel.
inline int64_t floorToInt(double x) {
  const int64_t i = static_cast<int64_t>(x);  // truncates towards zero
  return i - (static_cast<double>(i) > x ? 1 : 0);
}

// Integer division rounding towards minus infinity (b > 0).
inline int64_t floorDiv(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// The four random values at the corners of one value-noise lattice cell.
struct LatticeCell {
  int64_t ix = INT64_MIN, iy = INT64_MIN;  // the cell's lower corner; INT64_MIN: none yet
  double v00 = 0, v10 = 0, v01 = 0, v11 = 0;
};

// Value noise in [-1, 1]: random values on the integer lattice, blended with
// the quintic fade (C2 continuous). x, y are in lattice cells. `cell` is a
// cache of the last cell used with this key (neighbouring pixels share
// cells); it never changes the result.
inline double valueNoise(uint64_t key, double x, double y, LatticeCell& cell) {
  const int64_t ix = floorToInt(x), iy = floorToInt(y);
  const double fx = static_cast<double>(ix), fy = static_cast<double>(iy);
  if (ix != cell.ix || iy != cell.iy) {
    cell.ix = ix;
    cell.iy = iy;
    cell.v00 = unit(hash2(key, ix, iy));
    cell.v10 = unit(hash2(key, ix + 1, iy));
    cell.v01 = unit(hash2(key, ix, iy + 1));
    cell.v11 = unit(hash2(key, ix + 1, iy + 1));
  }
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * tx * (tx * (tx * 6.0 - 15.0) + 10.0);
  const double sy = ty * ty * ty * (ty * (ty * 6.0 - 15.0) + 10.0);
  const double top = cell.v00 + (cell.v10 - cell.v00) * sx, bottom = cell.v01 + (cell.v11 - cell.v01) * sx;
  return 2.0 * (top + (bottom - top) * sy) - 1.0;
}

}  // namespace landmesh::synth
