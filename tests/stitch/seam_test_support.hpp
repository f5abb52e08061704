// Geometry helpers for seam tests (stitch kernel and pipeline): a virtual
// sampled DSM with buildings and nodata blocks, random per-tile meshes whose
// seams disagree, the cut/pin/extract/merge/apply driver, welding by exact
// position, and the watertightness checks (cracks, T-junctions, non-manifold
// or flipped triangles, coverage of every pixel cell exactly once).
//
// Units: sampled pixels (sampling rate 1 in the RasterFrame), pixel size in
// metres; coordinates in the raster frame of core/mesh.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "landmesh/core/height_grid.hpp"
#include "landmesh/core/mesh.hpp"
#include "landmesh/core/raster_frame.hpp"
#include "landmesh/cut/cut_to_core.hpp"
#include "landmesh/stitch/stitch_seam.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh::test {

// A sampled DSM held in memory; nodata pixels come in rectangular blocks.
struct VirtualDsm {
  int64_t Ws = 0, Hs = 0;
  double pixel = 1.0;  // metres
  std::vector<float> z;  // Ws * Hs, row 0 north, NaN = nodata
  std::vector<PixelRect> holes;

  RasterFrame frame() const { return RasterFrame{Ws, Hs, 1, pixel, pixel}; }
  bool valid(int64_t c, int64_t r) const { return !std::isnan(z[static_cast<std::size_t>(r * Ws + c)]); }
  float at(int64_t c, int64_t r) const { return z[static_cast<std::size_t>(r * Ws + c)]; }
  // True when the fine cell with north-west pixel centre (c, r) has a nodata
  // corner (the grid mesh leaves it empty).
  bool cellTouchesNodata(int64_t c, int64_t r) const {
    return !valid(c, r) || !valid(c + 1, r) || !valid(c, r + 1) || !valid(c + 1, r + 1);
  }
};

// Heights: a tilted ground with noise plus random flat-roofed buildings
// (steps); optionally 1-3 nodata blocks of 1-4 pixels.
inline VirtualDsm makeVirtualDsm(int64_t Ws, int64_t Hs, double pixel, bool withNodata, std::mt19937& rng) {
  VirtualDsm d;
  d.Ws = Ws;
  d.Hs = Hs;
  d.pixel = pixel;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  d.z.resize(static_cast<std::size_t>(Ws * Hs));
  const double gx = u(rng) - 0.5, gy = u(rng) - 0.5;
  for (int64_t r = 0; r < Hs; ++r)
    for (int64_t c = 0; c < Ws; ++c) d.z[static_cast<std::size_t>(r * Ws + c)] = static_cast<float>(gx * c + gy * r + 0.5 * u(rng));
  const int buildings = static_cast<int>(u(rng) * 5);
  for (int b = 0; b < buildings; ++b) {
    const int64_t c0 = static_cast<int64_t>(u(rng) * Ws), r0 = static_cast<int64_t>(u(rng) * Hs);
    const int64_t c1 = std::min(Ws, c0 + 1 + static_cast<int64_t>(u(rng) * 6));
    const int64_t r1 = std::min(Hs, r0 + 1 + static_cast<int64_t>(u(rng) * 6));
    const float h = static_cast<float>(3.0 + 12.0 * u(rng));
    for (int64_t r = r0; r < r1; ++r)
      for (int64_t c = c0; c < c1; ++c) d.z[static_cast<std::size_t>(r * Ws + c)] += h;
  }
  if (withNodata) {
    const int blocks = 1 + static_cast<int>(u(rng) * 3);
    for (int b = 0; b < blocks; ++b) {
      PixelRect h;
      h.x0 = static_cast<int64_t>(u(rng) * Ws);
      h.y0 = static_cast<int64_t>(u(rng) * Hs);
      h.x1 = std::min(Ws, h.x0 + 1 + static_cast<int64_t>(u(rng) * 4));
      h.y1 = std::min(Hs, h.y0 + 1 + static_cast<int64_t>(u(rng) * 4));
      d.holes.push_back(h);
      for (int64_t r = h.y0; r < h.y1; ++r)
        for (int64_t c = h.x0; c < h.x1; ++c) d.z[static_cast<std::size_t>(r * Ws + c)] = NAN;
    }
  }
  return d;
}

// The window `w` (sampled pixels) of the DSM as a HeightGrid.
inline HeightGrid gridOf(const VirtualDsm& d, const PixelRect& w) {
  const RasterFrame f = d.frame();
  HeightGrid g;
  g.width = static_cast<int>(w.width());
  g.height = static_cast<int>(w.height());
  for (int64_t c = w.x0; c < w.x1; ++c) g.xs.push_back(f.columnX(c));
  for (int64_t r = w.y0; r < w.y1; ++r) g.ys.push_back(f.rowY(r));
  for (int64_t r = w.y0; r < w.y1; ++r)
    for (int64_t c = w.x0; c < w.x1; ++c) g.z.push_back(d.at(c, r));
  return g;
}

// A core (sampled pixels) in metres: its edges are the cut lines.
inline Rect coreRect(const RasterFrame& f, const PixelRect& core) {
  return Rect{f.edgeX(core.x0), f.edgeY(core.y1), f.edgeX(core.x1), f.edgeY(core.y0)};
}

// Moves vertices that are not on the window's border and have no nodata
// pixel within one pixel, then undoes moves until no triangle flips.
inline void jitterInterior(const VirtualDsm& d, const PixelRect& w,
                           const std::map<std::pair<int64_t, int64_t>, uint32_t>& index, double jitter,
                           std::mt19937& rng, TileMesh& m) {
  std::uniform_real_distribution<double> u(-jitter * d.pixel, jitter * d.pixel);
  const std::vector<Vec3> original = m.positions;
  for (const auto& [cr, v] : index) {
    const auto [c, r] = cr;
    if (c == w.x0 || c == w.x1 - 1 || r == w.y0 || r == w.y1 - 1) continue;
    bool nearNodata = false;
    for (int64_t rr = std::max<int64_t>(0, r - 1); rr <= std::min(d.Hs - 1, r + 1); ++rr)
      for (int64_t cc = std::max<int64_t>(0, c - 1); cc <= std::min(d.Ws - 1, c + 1); ++cc)
        nearNodata = nearNodata || !d.valid(cc, rr);
    if (nearNodata) continue;
    m.positions[v].x += u(rng);
    m.positions[v].y += u(rng);
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (const Tri& t : m.triangles)
      if (!(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]) > 0.0))
        for (uint32_t v : t.v) {
          changed = changed || !(m.positions[v] == original[v]);
          m.positions[v] = original[v];
        }
  }
}

// A random rectilinear sub-grid mesh of window `w`: a random subset of its
// columns and rows (always the window's border ones, and every column/row
// within one pixel of a nodata block, so that all tiles see the same hole
// footprint: exactly the fine cells with a nodata corner), each cell split
// along a random diagonal, cells touching nodata dropped. `density` is the
// probability of keeping any other column/row. `jitter` (pixels, < 0.5)
// moves interior vertices away from nodata by up to that much in x and y
// (undone where a triangle would flip), so seams get thin, varied fans.
inline TileMesh randomSubgridMesh(const VirtualDsm& d, const PixelRect& w, double density, std::mt19937& rng,
                                  double jitter = 0.0) {
  const RasterFrame f = d.frame();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto pick = [&](int64_t lo, int64_t hi, bool columns) {
    std::vector<int64_t> out;
    for (int64_t i = lo; i < hi; ++i) {
      bool keep = i == lo || i == hi - 1 || u(rng) < density;
      for (const PixelRect& h : d.holes)
        keep = keep || (columns ? (i >= h.x0 - 1 && i <= h.x1) : (i >= h.y0 - 1 && i <= h.y1));
      if (keep) out.push_back(i);
    }
    return out;
  };
  const std::vector<int64_t> cols = pick(w.x0, w.x1, true), rows = pick(w.y0, w.y1, false);
  TileMesh m;
  std::map<std::pair<int64_t, int64_t>, uint32_t> index;
  auto vertex = [&](int64_t c, int64_t r) {
    auto [it, inserted] = index.try_emplace({c, r}, static_cast<uint32_t>(m.positions.size()));
    if (inserted) m.positions.push_back({f.columnX(c), f.rowY(r), static_cast<double>(d.at(c, r))});
    return it->second;
  };
  for (std::size_t j = 0; j + 1 < rows.size(); ++j)
    for (std::size_t i = 0; i + 1 < cols.size(); ++i) {
      const int64_t c0 = cols[i], c1 = cols[i + 1], r0 = rows[j], r1 = rows[j + 1];
      bool nodata = false;
      for (int64_t r = r0; r <= r1 && !nodata; ++r)
        for (int64_t c = c0; c <= c1 && !nodata; ++c) nodata = !d.valid(c, r);
      if (nodata) continue;
      const uint32_t nw = vertex(c0, r0), ne = vertex(c1, r0), sw = vertex(c0, r1), se = vertex(c1, r1);
      if (u(rng) < 0.5) {
        m.triangles.push_back({{sw, se, ne}});
        m.triangles.push_back({{sw, ne, nw}});
      } else {
        m.triangles.push_back({{sw, se, nw}});
        m.triangles.push_back({{se, ne, nw}});
      }
    }
  if (jitter > 0) jitterInterior(d, w, index, jitter, rng, m);
  return m;
}

// One tile of a layout, after cut and pinSeamEnds.
struct SeamTile {
  TileKey key;
  PixelRect core, window;
  Rect coreM;
  CutSides sides;
  HeightGrid grid;
  TileMesh mesh;
};

enum SeamSide { kSeamWest = 0, kSeamEast = 1, kSeamNorth = 2, kSeamSouth = 3 };

inline SeamLine seamLineOf(const SeamTile& t, int side) {
  switch (side) {
    case kSeamWest: return {true, t.coreM.xmin};
    case kSeamEast: return {true, t.coreM.xmax};
    case kSeamNorth: return {false, t.coreM.ymax};
    default: return {false, t.coreM.ymin};
  }
}
inline bool hasSide(const CutSides& s, int side) {
  return side == kSeamWest ? s.west : side == kSeamEast ? s.east : side == kSeamNorth ? s.north : s.south;
}

// A neighbour pair: reference = west or north tile (index into the tiles).
struct SeamPair {
  int64_t reference = 0, moved = 0;
  bool vertical = true;
};

inline std::vector<SeamPair> seamPairs(const TilePlan& plan) {
  std::vector<SeamPair> out;
  for (int64_t i = 0; i < plan.tileCount(); ++i) {
    const TileKey k = plan.keyOf(i);
    if (plan.hasEast(k)) out.push_back({i, plan.indexOf({k.row, k.col + 1}), true});
    if (plan.hasSouth(k)) out.push_back({i, plan.indexOf({k.row + 1, k.col}), false});
  }
  return out;
}

// Cuts every tile's mesh (one per tile, of its meshWindow) and pins its seam
// ends, as the pipeline's cut stage does.
inline std::vector<SeamTile> cutTiles(const TilePlan& plan, const VirtualDsm& d, std::vector<TileMesh> windowMeshes) {
  const RasterFrame f = d.frame();
  std::vector<SeamTile> tiles;
  for (int64_t i = 0; i < plan.tileCount(); ++i) {
    SeamTile t;
    t.key = plan.keyOf(i);
    t.core = plan.core(t.key);
    t.window = plan.meshWindow(t.key);
    t.coreM = coreRect(f, t.core);
    t.sides = {plan.hasWest(t.key), plan.hasEast(t.key), plan.hasNorth(t.key), plan.hasSouth(t.key)};
    t.grid = gridOf(d, t.window);
    t.mesh = cutToCore(windowMeshes[static_cast<std::size_t>(i)], t.coreM, t.sides);
    pinSeamEnds(t.mesh, t.grid, t.coreM, t.sides);
    tiles.push_back(std::move(t));
  }
  return tiles;
}

// Extracts every cut side, merges the seams in the order `order` (indices
// into seamPairs(plan)), then applies them per tile west, east, north, south.
inline std::vector<TileMesh> stitchTiles(const TilePlan& plan, const std::vector<SeamTile>& tiles,
                                         const std::vector<std::size_t>& order, const StitchOptions& options) {
  std::vector<std::vector<SeamPoint>> sides(tiles.size() * 4);
  for (std::size_t i = 0; i < tiles.size(); ++i)
    for (int s = 0; s < 4; ++s)
      if (hasSide(tiles[i].sides, s)) sides[i * 4 + s] = extractSeamSide(tiles[i].mesh, seamLineOf(tiles[i], s));
  const std::vector<SeamPair> pairs = seamPairs(plan);
  std::vector<std::vector<Vec3>> mergedOf(tiles.size() * 4);
  for (std::size_t p : order) {
    const SeamPair& sp = pairs[p];
    const int refSide = sp.vertical ? kSeamEast : kSeamSouth, movedSide = sp.vertical ? kSeamWest : kSeamNorth;
    std::vector<Vec3> merged = mergeSeam(sides[static_cast<std::size_t>(sp.reference) * 4 + refSide],
                                         sides[static_cast<std::size_t>(sp.moved) * 4 + movedSide], options);
    mergedOf[static_cast<std::size_t>(sp.reference) * 4 + refSide] = merged;
    mergedOf[static_cast<std::size_t>(sp.moved) * 4 + movedSide] = std::move(merged);
  }
  std::vector<TileMesh> out;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    TileMesh m = tiles[i].mesh;
    for (int s = 0; s < 4; ++s)
      if (hasSide(tiles[i].sides, s)) applySeam(m, seamLineOf(tiles[i], s), mergedOf[i * 4 + s]);
    out.push_back(std::move(m));
  }
  return out;
}

// All tiles as one mesh, vertices welded by exact (x, y, z).
inline TileMesh weld(const std::vector<TileMesh>& tiles) {
  TileMesh out;
  std::map<std::tuple<double, double, double>, uint32_t> index;
  for (const TileMesh& m : tiles) {
    std::vector<uint32_t> remap(m.positions.size());
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      const Vec3& p = m.positions[v];
      auto [it, inserted] = index.try_emplace({p.x, p.y, p.z}, static_cast<uint32_t>(out.positions.size()));
      if (inserted) out.positions.push_back(p);
      remap[v] = it->second;
    }
    for (const Tri& t : m.triangles) out.triangles.push_back({{remap[t.v[0]], remap[t.v[1]], remap[t.v[2]]}});
  }
  return out;
}

// Triangles with zero or negative area seen from above.
inline int countFlipped(const TileMesh& m) {
  int n = 0;
  for (const Tri& t : m.triangles) n += !(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]) > 0.0);
  return n;
}

// Directed edges used twice (an undirected edge with > 2 faces, or two faces
// with inconsistent orientation).
inline int countNonManifold(const TileMesh& m) {
  std::set<std::pair<uint32_t, uint32_t>> seen;
  int n = 0;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) n += !seen.insert({t.v[k], t.v[(k + 1) % 3]}).second;
  return n;
}

// Boundary edges (one face) that are neither on the mesh hull (outer rows
// and columns of pixel centres) nor next to a fine cell touching nodata.
// Each is described in the returned list.
inline std::vector<std::string> crackEdges(const TileMesh& m, const VirtualDsm& d) {
  const RasterFrame f = d.frame();
  std::set<std::pair<uint32_t, uint32_t>> directed;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) directed.insert({t.v[k], t.v[(k + 1) % 3]});
  const double x0 = f.columnX(0), x1 = f.columnX(d.Ws - 1), y1 = f.rowY(0), y0 = f.rowY(d.Hs - 1);
  std::vector<std::string> out;
  for (const auto& [a, b] : directed) {
    if (directed.count({b, a})) continue;
    const Vec3 &pa = m.positions[a], &pb = m.positions[b];
    // A probe just outside the edge (to its right: faces are on the left).
    const double dx = pb.x - pa.x, dy = pb.y - pa.y, len = std::hypot(dx, dy);
    const double px = 0.5 * (pa.x + pb.x) + 1e-4 * d.pixel * dy / len;
    const double py = 0.5 * (pa.y + pb.y) - 1e-4 * d.pixel * dx / len;
    if (px <= x0 || px >= x1 || py <= y0 || py >= y1) continue;
    const int64_t c = static_cast<int64_t>(std::floor((px - x0) / d.pixel));
    const int64_t r = static_cast<int64_t>(std::floor((y1 - py) / d.pixel));
    if (d.cellTouchesNodata(c, r)) continue;
    std::ostringstream s;
    s.precision(17);
    s << "crack edge (" << pa.x << "," << pa.y << "," << pa.z << ")-(" << pb.x << "," << pb.y << "," << pb.z << ")";
    out.push_back(s.str());
  }
  return out;
}

// Vertices lying strictly inside an edge on one of `lines` (T-junctions),
// plus vertices at the same (x, y) with different z (a vertical crack).
inline int countTJunctions(const TileMesh& m, const std::vector<SeamLine>& lines) {
  int n = 0;
  std::map<std::pair<double, double>, int> xy;
  for (const Vec3& p : m.positions) n += ++xy[{p.x, p.y}] == 2;
  for (const SeamLine& line : lines) {
    std::vector<double> ts;
    for (const Vec3& p : m.positions)
      if (line.contains(p)) ts.push_back(line.along(p));
    std::sort(ts.begin(), ts.end());
    for (const Tri& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const Vec3 &a = m.positions[t.v[k]], &b = m.positions[t.v[(k + 1) % 3]];
        if (!line.contains(a) || !line.contains(b)) continue;
        const double lo = std::min(line.along(a), line.along(b)), hi = std::max(line.along(a), line.along(b));
        n += static_cast<int>(std::lower_bound(ts.begin(), ts.end(), hi) - std::upper_bound(ts.begin(), ts.end(), lo));
      }
  }
  return n;
}

// Point-in-triangle coverage: every fine cell is probed at two points with
// irrational offsets; a cell without nodata corner must be covered exactly
// once by the union of the tiles, a cell touching nodata never (when
// `holesExact`; else it may be covered once or not at all, as the grid
// mesh's half cells next to nodata). Returns the number of wrong probes.
inline int coverageErrors(const std::vector<TileMesh>& tiles, const VirtualDsm& d, bool holesExact = true) {
  const RasterFrame f = d.frame();
  const double x0 = f.columnX(0), y1 = f.rowY(0);
  const double offsets[2][2] = {{0.2 + 1e-3 * std::sqrt(2.0), 0.3 + 1e-3 * std::sqrt(3.0)},
                                {0.7 + 1e-3 * std::sqrt(5.0), 0.65 + 1e-3 * std::sqrt(7.0)}};
  const int64_t cw = d.Ws - 1, ch = d.Hs - 1;
  if (cw < 1 || ch < 1) return 0;
  std::vector<int> count(static_cast<std::size_t>(cw * ch * 2), 0);
  auto probe = [&](int64_t c, int64_t r, int k) {
    return std::pair{x0 + (static_cast<double>(c) + offsets[k][0]) * d.pixel,
                     y1 - (static_cast<double>(r) + offsets[k][1]) * d.pixel};
  };
  for (const TileMesh& m : tiles)
    for (const Tri& t : m.triangles) {
      const Vec3 &a = m.positions[t.v[0]], &b = m.positions[t.v[1]], &c = m.positions[t.v[2]];
      const double bx0 = std::min({a.x, b.x, c.x}), bx1 = std::max({a.x, b.x, c.x});
      const double by0 = std::min({a.y, b.y, c.y}), by1 = std::max({a.y, b.y, c.y});
      const int64_t c0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor((bx0 - x0) / d.pixel)) - 1);
      const int64_t c1 = std::min<int64_t>(cw - 1, static_cast<int64_t>(std::floor((bx1 - x0) / d.pixel)) + 1);
      const int64_t r0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor((y1 - by1) / d.pixel)) - 1);
      const int64_t r1 = std::min<int64_t>(ch - 1, static_cast<int64_t>(std::floor((y1 - by0) / d.pixel)) + 1);
      for (int64_t r = r0; r <= r1; ++r)
        for (int64_t cc = c0; cc <= c1; ++cc)
          for (int k = 0; k < 2; ++k) {
            const auto [px, py] = probe(cc, r, k);
            const Vec3 p{px, py, 0};
            if (orient2d(a, b, p) > 0 && orient2d(b, c, p) > 0 && orient2d(c, a, p) > 0)
              ++count[static_cast<std::size_t>((r * cw + cc) * 2 + k)];
          }
    }
  int errors = 0;
  for (int64_t r = 0; r < ch; ++r)
    for (int64_t c = 0; c < cw; ++c)
      for (int k = 0; k < 2; ++k) {
        const int n = count[static_cast<std::size_t>((r * cw + c) * 2 + k)];
        const bool hole = d.cellTouchesNodata(c, r);
        errors += hole ? (holesExact ? n != 0 : n > 1) : n != 1;
      }
  return errors;
}

// Every cut line of the plan (metres).
inline std::vector<SeamLine> cutLines(const TilePlan& plan, const RasterFrame& f) {
  std::vector<SeamLine> lines;
  for (int64_t c = 1; c < plan.Nw; ++c) lines.push_back({true, f.edgeX(c * plan.Cs)});
  for (int64_t r = 1; r < plan.Nh; ++r) lines.push_back({false, f.edgeY(r * plan.Cs)});
  return lines;
}

}  // namespace landmesh::test
