// The seam-merge stage gives the same tiles whatever order tiles finish in,
// and the stitched tiles are watertight along every interior seam.
#include "landmesh/pipeline/seam_board.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {
namespace {

// A virtual sampled DSM: rolling ground, random flat and gabled boxes, noise
// and nodata specks; a pure function of the sampled pixel.
struct VirtualDsm {
  unsigned seed;
  double nodataFraction;
  float at(int64_t col, int64_t row) const {
    auto hash = [&](int64_t a, int64_t b) {
      uint64_t h = (static_cast<uint64_t>(a) * 0x9E3779B97F4A7C15ull) ^ (static_cast<uint64_t>(b) * 0xC2B2AE3D27D4EB4Full) ^ seed;
      h ^= h >> 29;
      h *= 0xBF58476D1CE4E5B9ull;
      h ^= h >> 32;
      return static_cast<double>(h % 1000003) / 1000003.0;
    };
    if (hash(col, row * 7 + 3) < nodataFraction) return std::numeric_limits<float>::quiet_NaN();
    double z = 100.0 + 0.05 * col + 0.03 * row + 0.02 * hash(col, row);
    const int64_t bx = col / 9, by = row / 9;
    if (hash(bx, by) < 0.4) {
      const int64_t lx = col % 9, ly = row % 9;
      if (lx >= 1 && lx <= 7 && ly >= 2 && ly <= 7) z += 4.0 + 3.0 * hash(by, bx) - (hash(bx + 1, by) < 0.5 ? 0.6 * std::abs(lx - 4) : 0.0);
    }
    return static_cast<float>(z);
  }
};

HeightGrid windowGrid(const RunContext& ctx, const VirtualDsm& dsm, TileKey k) {
  const PixelRect w = ctx.plan.meshWindow(k);
  HeightGrid g;
  g.width = static_cast<int>(w.width());
  g.height = static_cast<int>(w.height());
  for (int64_t c = w.x0; c < w.x1; ++c) g.xs.push_back(ctx.frame.columnX(c));
  for (int64_t r = w.y0; r < w.y1; ++r) g.ys.push_back(ctx.frame.rowY(r));
  for (int64_t r = w.y0; r < w.y1; ++r)
    for (int64_t c = w.x0; c < w.x1; ++c) g.z.push_back(dsm.at(c, r));
  return g;
}

RunContext makeContext(int64_t W, int64_t H, TilingParams t, double pixel) {
  RunContext ctx;
  EXPECT_TRUE(makeTilePlan(W, H, t, &ctx.plan).isOk());
  ctx.frame = RasterFrame{W, H, t.sampling, pixel, pixel};
  ctx.config.tiling = t;
  ctx.config.simplifyOptions.maxError = 0.3;
  return ctx;
}

using Key3 = std::tuple<double, double, double>;

// Edges on interior seam lines used by exactly one triangle, away from nodata.
int64_t seamCracks(const RunContext& ctx, const VirtualDsm& dsm, const std::vector<TileMesh>& tiles) {
  std::map<std::pair<Key3, Key3>, int> edges;
  for (const TileMesh& m : tiles)
    for (const Tri& t : m.triangles)
      for (int e = 0; e < 3; ++e) {
        const Vec3 &a = m.positions[t.v[e]], &b = m.positions[t.v[(e + 1) % 3]];
        Key3 ka{a.x, a.y, a.z}, kb{b.x, b.y, b.z};
        if (kb < ka) std::swap(ka, kb);
        ++edges[{ka, kb}];
      }
  std::vector<double> xs, ys;
  for (int64_t c = 1; c < ctx.plan.Nw; ++c) xs.push_back(ctx.frame.edgeX(c * ctx.plan.Cs));
  for (int64_t r = 1; r < ctx.plan.Nh; ++r) ys.push_back(ctx.frame.edgeY(r * ctx.plan.Cs));
  auto nearNodata = [&](double x, double y) {
    const double px = ctx.frame.pixelW * ctx.frame.s;
    const int64_t c = static_cast<int64_t>(x / px), r = static_cast<int64_t>((ctx.frame.heightMetres() - y) / px);
    for (int64_t dr = -2; dr <= 2; ++dr)
      for (int64_t dc = -2; dc <= 2; ++dc) {
        const int64_t cc = c + dc, rr = r + dr;
        if (cc >= 0 && rr >= 0 && cc < ctx.plan.Ws && rr < ctx.plan.Hs && std::isnan(dsm.at(cc, rr))) return true;
      }
    return false;
  };
  int64_t cracks = 0;
  for (const auto& [edge, count] : edges) {
    const auto& [a, b] = edge;
    const bool onX = std::get<0>(a) == std::get<0>(b) && std::count(xs.begin(), xs.end(), std::get<0>(a));
    const bool onY = std::get<1>(a) == std::get<1>(b) && std::count(ys.begin(), ys.end(), std::get<1>(a));
    if (!onX && !onY) continue;
    if (count == 2) continue;
    if (nearNodata((std::get<0>(a) + std::get<0>(b)) / 2, (std::get<1>(a) + std::get<1>(b)) / 2)) continue;
    ++cracks;
  }
  return cracks;
}

std::vector<TileMesh> stitchInOrder(const RunContext& ctx, const std::vector<ParkedTile>& parked,
                                    const std::vector<int64_t>& order) {
  SeamBoard board(ctx.plan, ctx.config.stitchOptions);
  std::vector<TileMesh> out(parked.size());
  std::vector<int> released(parked.size(), 0);
  for (int64_t i : order) {
    for (WritePtr& job : board.add(std::make_shared<ParkedTile>(parked[static_cast<std::size_t>(i)]))) {
      const int64_t idx = ctx.plan.indexOf(job->tile->result.key);
      ++released[static_cast<std::size_t>(idx)];
      EXPECT_TRUE(stitchStage(ctx, *job, &out[static_cast<std::size_t>(idx)]).isOk());
    }
  }
  EXPECT_EQ(board.waiting(), 0u);
  for (int r : released) EXPECT_EQ(r, 1);
  return out;
}

struct Layout {
  int64_t W, H;
  TilingParams tiling;
  double nodata;
};

TEST(SeamBoard, AnyFinishOrderGivesTheSameWatertightTiles) {
  const Layout layouts[] = {
      {70, 50, {24, 3, 1}, 0.0},   {70, 50, {24, 3, 1}, 0.02}, {97, 13, {16, 2, 1}, 0.01},  // 1 x N
      {13, 97, {16, 2, 1}, 0.01},  {66, 51, {16, 1, 1}, 0.0},  // boundary tiles of 2 and 3 px
      {120, 90, {30, 4, 2}, 0.01}, {100, 100, {27, 3, 3}, 0.0},
  };
  unsigned seed = 1;
  for (const Layout& L : layouts) {
    RunContext ctx = makeContext(L.W, L.H, L.tiling, 0.5);
    VirtualDsm dsm{seed++, L.nodata};
    std::vector<ParkedTile> parked;
    for (int64_t i = 0; i < ctx.plan.tileCount(); ++i) {
      DenseTile tile;
      tile.result.key = ctx.plan.keyOf(i);
      tile.grid = windowGrid(ctx, dsm, tile.result.key);
      meshStage(ctx, tile);
      simplifyStage(ctx, tile);
      parked.push_back(*cutStage(ctx, tile));
      ASSERT_TRUE(parked.back().result.status.isOk());
    }
    std::vector<int64_t> order(parked.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int64_t>(i);
    const std::vector<TileMesh> reference = stitchInOrder(ctx, parked, order);
    EXPECT_EQ(seamCracks(ctx, dsm, reference), 0) << "layout " << L.W << "x" << L.H << " C=" << L.tiling.tileSize;
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 4; ++trial) {
      if (trial == 0) std::reverse(order.begin(), order.end());
      else std::shuffle(order.begin(), order.end(), rng);
      const std::vector<TileMesh> again = stitchInOrder(ctx, parked, order);
      for (std::size_t i = 0; i < again.size(); ++i) EXPECT_TRUE(again[i] == reference[i]) << "tile " << i;
    }
  }
}

TEST(SeamBoard, FailedTileReleasesItsNeighboursUnstitched) {
  RunContext ctx = makeContext(40, 20, {20, 2, 1}, 1.0);
  VirtualDsm dsm{7, 0.0};
  std::vector<ParkedPtr> parked;
  for (int64_t i = 0; i < 2; ++i) {
    DenseTile tile;
    tile.result.key = ctx.plan.keyOf(i);
    tile.grid = windowGrid(ctx, dsm, tile.result.key);
    meshStage(ctx, tile);
    parked.push_back(cutStage(ctx, tile));
  }
  parked[1]->result.status = Status::runtime("tile 0_1: simulated failure");
  SeamBoard board(ctx.plan, ctx.config.stitchOptions);
  // The failed tile waits like any other, so its neighbour's seam can be settled.
  EXPECT_TRUE(board.add(parked[1]).empty());
  auto jobs = board.add(parked[0]);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0]->tile->result.key, (TileKey{0, 0}));
  EXPECT_FALSE(jobs[0]->stitched[kEast]);
  EXPECT_FALSE(jobs[1]->tile->result.status.isOk());
  EXPECT_EQ(board.waiting(), 0u);
}

}  // namespace
}  // namespace landmesh
