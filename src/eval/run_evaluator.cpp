// Evaluator of a run's output folder (see the header for what is measured).
//
// Steps: read report.json -> reduce the DSM to the sampled grid -> read every
// tile's OBJ (+ MTL, JPEG name) -> weld vertices by exact value -> edge
// topology (sorted directed edge keys) -> cracks and T-junctions on boundary
// edges -> one rasterisation pass per tile over sampled pixel centres for
// coverage, nodata contact, vertical error and texture error -> summaries.
#include "landmesh/eval/run_evaluator.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "eval_inputs.hpp"
#include "landmesh/fill/fill_small_holes.hpp"
#include "obj_reader.hpp"

namespace landmesh {
namespace fs = std::filesystem;

namespace {

using eval::ObjFace;
using eval::ObjMesh;
using eval::RgbImage;
using eval::SampledDsm;

// What the evaluator needs from report.json.
struct RunLayout {
  std::array<double, 3> origin{};
  int64_t Cs = 0, Ws = 0, Hs = 0, Nw = 0, Nh = 0;
  int64_t sampling = 1;
  int64_t fillHoles = 0;  // options.fill_holes (sampled pixels; 0 when absent)
};

Status readRunLayout(const fs::path& path, RunLayout* out) {
  std::string text;
  LANDMESH_RETURN_IF_ERROR(eval::readWholeFile(path.string(), &text));
  const std::string name = path.string();
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return Status::badInput(name + ": not a JSON object");
  try {
    const auto& o = j.at("origin");
    if (!o.is_array() || o.size() != 3) return Status::badInput(name + ": 'origin' is not [x0, y0, z0]");
    for (int k = 0; k < 3; ++k) out->origin[static_cast<size_t>(k)] = o.at(static_cast<size_t>(k)).get<double>();
    const auto& p = j.at("plan");
    out->Cs = p.at("Cs").get<int64_t>();
    out->Ws = p.at("Ws").get<int64_t>();
    out->Hs = p.at("Hs").get<int64_t>();
    out->Nw = p.at("Nw").get<int64_t>();
    out->Nh = p.at("Nh").get<int64_t>();
    out->sampling = 1;
    if (j.contains("options") && j["options"].contains("sampling"))
      out->sampling = j["options"]["sampling"].get<int64_t>();
    out->fillHoles = 0;
    if (j.contains("options") && j["options"].contains("fill_holes"))
      out->fillHoles = j["options"]["fill_holes"].get<int64_t>();
  } catch (const nlohmann::json::exception& e) {
    return Status::badInput(name + ": " + e.what());
  }
  if (out->Cs < 1 || out->Ws < 1 || out->Hs < 1 || out->Nw < 1 || out->Nh < 1 || out->sampling < 1)
    return Status::badInput(name + ": plan or sampling values must be >= 1");
  return Status::ok();
}

// A tile as read from disk.
struct TileInput {
  std::string objPath;
  int64_t row = -1, col = -1;  // from the name R_C.obj, -1 when it does not follow it
  ObjMesh mesh;
  std::string texturePath;     // empty: untextured
  std::vector<uint32_t> welded;  // local vertex -> welded vertex
};

bool parseTileName(const std::string& stem, int64_t* row, int64_t* col) {
  auto us = stem.find('_');
  if (us == std::string::npos || us == 0 || us + 1 == stem.size()) return false;
  try {
    size_t a = 0, b = 0;
    int64_t r = std::stoll(stem.substr(0, us), &a);
    int64_t c = std::stoll(stem.substr(us + 1), &b);
    if (a != us || b != stem.size() - us - 1 || r < 0 || c < 0) return false;
    *row = r, *col = c;
    return true;
  } catch (...) {
    return false;
  }
}

Status readTiles(const fs::path& tilesDir, const RunLayout& layout, std::vector<TileInput>* tiles) {
  std::error_code ec;
  if (!fs::is_directory(tilesDir, ec)) return Status::badInput(tilesDir.string() + ": no tiles folder");
  std::vector<fs::path> objs;
  for (const auto& e : fs::directory_iterator(tilesDir, ec))
    if (e.is_regular_file() && e.path().extension() == ".obj") objs.push_back(e.path());
  if (ec) return Status::badInput(tilesDir.string() + ": cannot list: " + ec.message());
  if (objs.empty()) return Status::badInput(tilesDir.string() + ": no *.obj tiles (was the run made with --formats obj?)");
  std::sort(objs.begin(), objs.end());
  tiles->clear();
  tiles->resize(objs.size());
  for (size_t t = 0; t < objs.size(); ++t) {
    TileInput& tile = (*tiles)[t];
    tile.objPath = objs[t].string();
    parseTileName(objs[t].stem().string(), &tile.row, &tile.col);
    LANDMESH_RETURN_IF_ERROR(eval::readObj(tile.objPath, &tile.mesh));
    if (tile.mesh.origin) {
      for (int k = 0; k < 2; ++k)
        if (std::abs((*tile.mesh.origin)[static_cast<size_t>(k)] - layout.origin[static_cast<size_t>(k)]) > 1e-3)
          return Status::badInput(tile.objPath + ": '# origin' differs from report.json's origin");
    }
    if (!tile.mesh.mtllib.empty()) {
      fs::path mtl = objs[t].parent_path() / tile.mesh.mtllib;
      std::string tex;
      LANDMESH_RETURN_IF_ERROR(eval::readMtlTexture(mtl.string(), &tex));
      if (!tex.empty()) tile.texturePath = (mtl.parent_path() / tex).string();
    }
  }
  return Status::ok();
}

struct PosKey {
  uint64_t x, y, z;
  bool operator==(const PosKey&) const = default;
};
struct PosKeyHash {
  size_t operator()(const PosKey& k) const {
    uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= (k.y + 0x7F4A7C15ull + (h << 6) + (h >> 2)) * 0xC2B2AE3D27D4EB4Full;
    h ^= (k.z + 0x165667B19E3779F9ull + (h << 6) + (h >> 2)) * 0x94D049BB133111EBull;
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

// Squared distance from p to segment ab, with x and y scaled by 1/sx, 1/sy.
double segmentDistance2(double px, double py, double ax, double ay, double bx, double by, double sx, double sy) {
  px /= sx, ax /= sx, bx /= sx;
  py /= sy, ay /= sy, by /= sy;
  double dx = bx - ax, dy = by - ay;
  double l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / l2, 0.0, 1.0) : 0.0;
  double ex = ax + t * dx - px, ey = ay + t * dy - py;
  return ex * ex + ey * ey;
}

// Bilinear sample of an RGB image at continuous pixel coordinates (pixel
// centres at integer + 0.5 are (c, r) = integers here), clamped to the edge.
std::array<double, 3> sampleBilinear(const RgbImage& img, double c, double r) {
  c = std::clamp(c, 0.0, static_cast<double>(img.width - 1));
  r = std::clamp(r, 0.0, static_cast<double>(img.height - 1));
  int c0 = static_cast<int>(std::floor(c)), r0 = static_cast<int>(std::floor(r));
  int c1 = std::min(c0 + 1, img.width - 1), r1 = std::min(r0 + 1, img.height - 1);
  double fc = c - c0, fr = r - r0;
  std::array<double, 3> out{};
  auto px = [&](int cc, int rr, int ch) {
    return static_cast<double>(img.rgb[(static_cast<size_t>(rr) * static_cast<size_t>(img.width) + static_cast<size_t>(cc)) * 3 + static_cast<size_t>(ch)]);
  };
  for (int ch = 0; ch < 3; ++ch)
    out[static_cast<size_t>(ch)] = (1 - fr) * ((1 - fc) * px(c0, r0, ch) + fc * px(c1, r0, ch)) +
                                   fr * ((1 - fc) * px(c0, r1, ch) + fc * px(c1, r1, ch));
  return out;
}

struct ErrorAccumulator {
  int64_t n = 0;
  double sumSq = 0, max = 0;
  void add(double e) {
    ++n;
    sumSq += e * e;
    max = std::max(max, std::abs(e));
  }
  double rmse() const { return n ? std::sqrt(sumSq / static_cast<double>(n)) : std::nan(""); }
  double maxOrNan() const { return n ? max : std::nan(""); }
};

// The sampled grid's geometry in the raster frame (metres).
struct GridGeometry {
  const SampledDsm& dsm;
  double cellW, cellH;  // a sampled pixel
  int64_t colOf(double x) const { return static_cast<int64_t>(std::floor(x / cellW)); }
  int64_t rowOf(double y) const { return static_cast<int64_t>(std::floor((dsm.frame.heightMetres() - y) / cellH)); }
};

// report.json's plan and origin against the DSM they claim to describe.
Status checkLayoutAgainstDsm(const EvalOptions& options, const fs::path& reportPath, const RunLayout& layout,
                             const SampledDsm& dsm) {
  if (dsm.Ws != layout.Ws || dsm.Hs != layout.Hs)
    return Status::badInput(reportPath.string() + ": plan Ws x Hs = " + std::to_string(layout.Ws) + " x " +
                            std::to_string(layout.Hs) + " does not match " + options.dsmPath + " (" +
                            std::to_string(dsm.Ws) + " x " + std::to_string(dsm.Hs) + " at sampling " +
                            std::to_string(layout.sampling) + ")");
  const double west = dsm.geo[0], south = dsm.geo[3] + static_cast<double>(dsm.frame.H) * dsm.geo[5];
  const double tol = 1e-3 * std::max(1.0, dsm.frame.pixelW);
  if (std::abs(layout.origin[0] - west) > tol || std::abs(layout.origin[1] - south) > tol)
    return Status::badInput(reportPath.string() + ": origin is not the west/south edge of " + options.dsmPath);
  return Status::ok();
}

// Tiles of the plan with no R_C.obj.
int64_t countMissingTiles(const std::vector<TileInput>& tiles, const RunLayout& layout) {
  std::vector<char> present(static_cast<size_t>(layout.Nw * layout.Nh), 0);
  for (const auto& t : tiles)
    if (t.row >= 0 && t.row < layout.Nh && t.col >= 0 && t.col < layout.Nw)
      present[static_cast<size_t>(t.row * layout.Nw + t.col)] = 1;
  return std::count(present.begin(), present.end(), 0);
}

// Welds every tile's vertices by exact parsed value into `pos` (each tile's
// `welded` maps its vertices there; its own positions are released).
Status weldVertices(std::vector<TileInput>& tiles, std::vector<Vec3>* pos) {
  std::unordered_map<PosKey, uint32_t, PosKeyHash> index;
  for (auto& t : tiles) {
    t.welded.resize(t.mesh.positions.size());
    for (size_t k = 0; k < t.mesh.positions.size(); ++k) {
      const Vec3& p = t.mesh.positions[k];
      PosKey key{std::bit_cast<uint64_t>(p.x), std::bit_cast<uint64_t>(p.y), std::bit_cast<uint64_t>(p.z)};
      auto [it, inserted] = index.try_emplace(key, static_cast<uint32_t>(pos->size()));
      if (inserted) pos->push_back(p);
      t.welded[k] = it->second;
    }
    if (pos->size() >= (1u << 31)) return Status::badInput(t.objPath + ": too many vertices for the evaluator");
    t.mesh.positions = {};
  }
  return Status::ok();
}

// Every tile's triangles on welded vertices, in tile order.
struct WeldedTriangles {
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<char> usable;  // three distinct vertices and a non-zero area (rasterised)
};

bool repeatsVertex(const std::array<uint32_t, 3>& w) { return w[0] == w[1] || w[1] == w[2] || w[0] == w[2]; }

// Counts degenerate (repeated vertex, or twice-area within areaTol) and
// flipped (clockwise from above) triangles into `rep`.
WeldedTriangles weldTriangles(const std::vector<TileInput>& tiles, const std::vector<Vec3>& pos, double areaTol,
                              EvalReport* rep) {
  WeldedTriangles out;
  size_t n = 0;
  for (const auto& t : tiles) n += t.mesh.faces.size();
  out.tris.reserve(n);
  out.usable.reserve(n);
  for (const auto& t : tiles)
    for (const auto& f : t.mesh.faces) {
      std::array<uint32_t, 3> w{t.welded[f.v[0]], t.welded[f.v[1]], t.welded[f.v[2]]};
      out.tris.push_back(w);
      const bool repeated = repeatsVertex(w);
      const double a2 = orient2d(pos[w[0]], pos[w[1]], pos[w[2]]);
      const bool zero = std::abs(a2) <= areaTol;
      if (repeated || zero) ++rep->degenerate;
      else if (a2 < 0) ++rep->flipped;
      out.usable.push_back(!repeated && !zero);
    }
  return out;
}

// Edge topology from sorted directed edge keys, (min << 32 | max) << 1 |
// (direction is max -> min). Returns the boundary edges (one triangle),
// directed as their triangle uses them; counts non-manifold and
// mis-oriented edges into `rep`.
std::vector<std::pair<uint32_t, uint32_t>> boundaryEdges(const std::vector<std::array<uint32_t, 3>>& tris,
                                                         EvalReport* rep) {
  std::vector<uint64_t> keys;
  keys.reserve(tris.size() * 3);
  for (const auto& w : tris) {
    if (repeatsVertex(w)) continue;
    for (int k = 0; k < 3; ++k) {
      uint64_t a = w[static_cast<size_t>(k)], b = w[static_cast<size_t>((k + 1) % 3)];
      keys.push_back(((std::min(a, b) << 32 | std::max(a, b)) << 1) | (a > b ? 1u : 0u));
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::pair<uint32_t, uint32_t>> boundary;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    int64_t backward = 0;
    while (j < keys.size() && (keys[j] >> 1) == (keys[i] >> 1)) backward += static_cast<int64_t>(keys[j++] & 1u);
    const int64_t n = static_cast<int64_t>(j - i);
    const uint32_t lo = static_cast<uint32_t>(keys[i] >> 33), hi = static_cast<uint32_t>((keys[i] >> 1) & 0xFFFFFFFFu);
    if (n == 1) {
      boundary.emplace_back(backward ? hi : lo, backward ? lo : hi);
    } else if (n > 2) {
      ++rep->nonManifoldEdges;
    } else if (backward != 1) {
      ++rep->misorientedEdges;
    }
    i = j;
  }
  return boundary;
}

// Whether segment ab passes within 1.5 sampled pixels of an invalid sampled
// pixel centre (a nodata rim).
bool nearNodata(const GridGeometry& g, const Vec3& a, const Vec3& b) {
  const SampledDsm& dsm = g.dsm;
  const double len = std::hypot((b.x - a.x) / g.cellW, (b.y - a.y) / g.cellH);
  const int64_t steps = static_cast<int64_t>(std::ceil(len * 2.0)) + 1;
  for (int64_t k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(steps);
    const int64_t ci = g.colOf(a.x + t * (b.x - a.x)), rj = g.rowOf(a.y + t * (b.y - a.y));
    for (int64_t j = std::max<int64_t>(0, rj - 2); j <= std::min(dsm.Hs - 1, rj + 2); ++j)
      for (int64_t i = std::max<int64_t>(0, ci - 2); i <= std::min(dsm.Ws - 1, ci + 2); ++i)
        if (!dsm.valid(i, j) &&
            segmentDistance2(dsm.xs[static_cast<size_t>(i)], dsm.ys[static_cast<size_t>(j)], a.x, a.y, b.x, b.y,
                             g.cellW, g.cellH) <= 1.5 * 1.5)
          return true;
  }
  return false;
}

// Cracks: boundary edges neither on one side of the raster hull (the
// outermost sampled pixel centres, 1e-6 m) nor along a nodata rim.
int64_t countCracks(const GridGeometry& g, const std::vector<Vec3>& pos,
                    const std::vector<std::pair<uint32_t, uint32_t>>& boundary) {
  const SampledDsm& dsm = g.dsm;
  const double hullW = dsm.xs.front(), hullE = dsm.xs.back(), hullN = dsm.ys.front(), hullS = dsm.ys.back();
  const bool anyInvalid = std::any_of(dsm.z.begin(), dsm.z.end(), [](double v) { return v != v; });
  const double hullTol = 1e-6;
  auto on = [&](double va, double vb, double line) {
    return std::abs(va - line) <= hullTol && std::abs(vb - line) <= hullTol;
  };
  int64_t cracks = 0;
  for (const auto& [ia, ib] : boundary) {
    const Vec3 &a = pos[ia], &b = pos[ib];
    if (on(a.x, b.x, hullW) || on(a.x, b.x, hullE) || on(a.y, b.y, hullN) || on(a.y, b.y, hullS)) continue;
    if (anyInvalid && nearNodata(g, a, b)) continue;
    ++cracks;
  }
  return cracks;
}

// T-junctions: (boundary vertex, boundary edge) pairs with the vertex
// strictly inside the edge and within 1e-6 m of its line (not less: the
// writer rounds x and y to 6 decimals, 5e-7 m). Vertices are found through
// a grid of sampled cells along each edge.
int64_t countTJunctions(const GridGeometry& g, const std::vector<Vec3>& pos,
                        const std::vector<std::pair<uint32_t, uint32_t>>& boundary) {
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  auto cellKey = [](int64_t ci, int64_t rj) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(ci)) << 32) | static_cast<uint32_t>(rj);
  };
  std::vector<uint32_t> bverts;
  for (const auto& e : boundary) bverts.push_back(e.first), bverts.push_back(e.second);
  std::sort(bverts.begin(), bverts.end());
  bverts.erase(std::unique(bverts.begin(), bverts.end()), bverts.end());
  for (uint32_t v : bverts) grid[cellKey(g.colOf(pos[v].x), g.rowOf(pos[v].y))].push_back(v);
  const double tol = 1e-6;
  int64_t count = 0;
  std::vector<uint32_t> cand;
  for (const auto& [ia, ib] : boundary) {
    const Vec3 &a = pos[ia], &b = pos[ib];
    const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
    if (len <= tol) continue;
    cand.clear();
    const int64_t steps = static_cast<int64_t>(std::ceil(std::hypot(dx / g.cellW, dy / g.cellH) * 2.0)) + 1;
    for (int64_t k = 0; k <= steps; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(steps);
      const int64_t ci = g.colOf(a.x + t * dx), rj = g.rowOf(a.y + t * dy);
      for (int64_t dj = -1; dj <= 1; ++dj)
        for (int64_t di = -1; di <= 1; ++di) {
          auto it = grid.find(cellKey(ci + di, rj + dj));
          if (it != grid.end()) cand.insert(cand.end(), it->second.begin(), it->second.end());
        }
    }
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    for (uint32_t v : cand) {
      if (v == ia || v == ib) continue;
      const Vec3& p = pos[v];
      const double along = ((p.x - a.x) * dx + (p.y - a.y) * dy) / len;
      const double across = std::abs((p.y - a.y) * dx - (p.x - a.x) * dy) / len;
      if (across <= tol && along > tol && along < len - tol) ++count;
    }
  }
  return count;
}

// Per sampled column (or row) of `n`: within `band` of a core boundary k * Cs.
std::vector<char> seamBandFlags(int64_t n, int64_t Cs, double band) {
  std::vector<char> f(static_cast<size_t>(n), 0);
  for (int64_t i = 0; i < n; ++i) {
    const double c = static_cast<double>(i) + 0.5;
    const int64_t k = static_cast<int64_t>(std::llround(c / static_cast<double>(Cs)));
    if (k > 0 && k * Cs < n && std::abs(c - static_cast<double>(k * Cs)) < band) f[static_cast<size_t>(i)] = 1;
  }
  return f;
}

// The rasterisation pass's state over the sampled grid.
struct RasterPass {
  const GridGeometry& g;
  const RunLayout& layout;
  const RgbImage* ortho;  // null: no texture measurement
  std::vector<char> seamCol, seamRow;
  // Test-point shifts towards the raster interior (east and south, except on
  // the last column / row), a small irrational-ish fraction of a sampled pixel.
  double shiftX, shiftY;
  std::vector<uint16_t> cover;  // triangles covering each pixel's shifted point
  std::vector<char> sampled;    // error measured once per pixel
  ErrorAccumulator errAll, errSeam, errInterior;
  int64_t nodataTouching = 0;
  // --fill-holes: the pixels the run filled (empty: none), measured apart.
  const std::vector<uint8_t>* filled = nullptr;
  ErrorAccumulator errFilled;
};

// The texture of one tile as it is being measured.
struct TileTexture {
  const RgbImage* image = nullptr;  // null: untextured
  double sum = 0;
  int64_t n = 0;
};

// One triangle over the sampled pixel centres of its bounding box: coverage
// at each centre's shifted point, nodata contact on the closed triangle,
// vertical and texture error at the centre itself.
void rasteriseTriangle(RasterPass& p, const Vec3& A, const Vec3& B, const Vec3& C, const ObjMesh& mesh,
                       const ObjFace& face, TileTexture& tex) {
  const SampledDsm& dsm = p.g.dsm;
  const double a2 = orient2d(A, B, C);
  const double sg = a2 > 0 ? 1.0 : -1.0;
  const double lenBC = std::hypot(C.x - B.x, C.y - B.y), lenCA = std::hypot(A.x - C.x, A.y - C.y),
               lenAB = std::hypot(B.x - A.x, B.y - A.y);
  const bool uvOk = tex.image && p.ortho && face.hasUv();
  std::array<double, 3> us{}, vs{};
  if (uvOk)
    for (int k = 0; k < 3; ++k) {
      us[static_cast<size_t>(k)] = mesh.uvs[static_cast<size_t>(face.vt[k])][0];
      vs[static_cast<size_t>(k)] = mesh.uvs[static_cast<size_t>(face.vt[k])][1];
    }
  const double tol = 1e-6;  // metres: nodata contact on the closed triangle, above the writer's rounding
  // The pixel range must include centres whose shifted test point S falls
  // inside, not only those whose centre P does.
  const double padX = tol + 2 * p.shiftX, padY = tol + 2 * p.shiftY;
  const double xmin = std::min({A.x, B.x, C.x}) - padX, xmax = std::max({A.x, B.x, C.x}) + padX;
  const double ymin = std::min({A.y, B.y, C.y}) - padY, ymax = std::max({A.y, B.y, C.y}) + padY;
  const int64_t i0 = std::lower_bound(dsm.xs.begin(), dsm.xs.end(), xmin) - dsm.xs.begin();
  const int64_t i1 = std::upper_bound(dsm.xs.begin(), dsm.xs.end(), xmax) - dsm.xs.begin();
  const int64_t j0 = std::lower_bound(dsm.ys.begin(), dsm.ys.end(), ymax, std::greater<double>()) - dsm.ys.begin();
  const int64_t j1 = std::upper_bound(dsm.ys.begin(), dsm.ys.end(), ymin, std::greater<double>()) - dsm.ys.begin();
  bool touchesNodata = false;
  for (int64_t j = j0; j < j1; ++j) {
    const double py = dsm.ys[static_cast<size_t>(j)];
    const double sy = j + 1 < dsm.Hs ? py - p.shiftY : py + p.shiftY;
    for (int64_t i = i0; i < i1; ++i) {
      const double px = dsm.xs[static_cast<size_t>(i)];
      const Vec3 P{px, py, 0};
      const double w0 = sg * orient2d(B, C, P), w1 = sg * orient2d(C, A, P), w2 = sg * orient2d(A, B, P);
      const bool valid = dsm.valid(i, j);
      if (!valid && w0 >= -tol * lenBC && w1 >= -tol * lenCA && w2 >= -tol * lenAB) touchesNodata = true;
      const Vec3 S{i + 1 < dsm.Ws ? px + p.shiftX : px - p.shiftX, sy, 0};
      // Coverage is decided at the shifted point S (each point in exactly
      // one triangle of a watertight mesh).
      if (sg * orient2d(B, C, S) > 0 && sg * orient2d(C, A, S) > 0 && sg * orient2d(A, B, S) > 0) {
        uint16_t& c = p.cover[static_cast<size_t>(j * dsm.Ws + i)];
        if (c < std::numeric_limits<uint16_t>::max()) ++c;
      }
      // Error and texture are measured at the pixel centre P itself, on
      // the first triangle whose closed projection contains it (at S, a
      // sliver passing between P and S would be extrapolated).
      const double eps = 1e-12 * std::abs(a2);
      if (!valid || w0 < -eps || w1 < -eps || w2 < -eps) continue;
      char& measured = p.sampled[static_cast<size_t>(j * dsm.Ws + i)];
      if (measured) continue;
      measured = 1;
      const double b0 = w0 / std::abs(a2), b1 = w1 / std::abs(a2), b2 = 1.0 - b0 - b1;
      const double e = b0 * A.z + b1 * B.z + b2 * C.z - dsm.at(i, j);
      if (p.filled && (*p.filled)[static_cast<size_t>(j * dsm.Ws + i)]) {
        p.errFilled.add(e);  // against the filled height, not the DSM's
      } else {
        p.errAll.add(e);
        (p.seamCol[static_cast<size_t>(i)] || p.seamRow[static_cast<size_t>(j)] ? p.errSeam : p.errInterior).add(e);
      }
      if (!uvOk) continue;
      const double u = b0 * us[0] + b1 * us[1] + b2 * us[2];
      const double v = b0 * vs[0] + b1 * vs[1] + b2 * vs[2];
      const RgbImage& ortho = *p.ortho;
      const double E = p.layout.origin[0] + px, N = p.layout.origin[1] + py;
      const double oc = (E - ortho.geo[0]) / ortho.geo[1] - 0.5, orr = (N - ortho.geo[3]) / ortho.geo[5] - 0.5;
      if (oc < -0.5 || orr < -0.5 || oc > ortho.width - 0.5 || orr > ortho.height - 0.5) continue;
      const auto ref = sampleBilinear(ortho, oc, orr);
      const auto got = sampleBilinear(*tex.image, u * tex.image->width - 0.5, (1.0 - v) * tex.image->height - 0.5);
      tex.sum += (std::abs(got[0] - ref[0]) + std::abs(got[1] - ref[1]) + std::abs(got[2] - ref[2])) / 3.0;
      ++tex.n;
    }
  }
  if (touchesNodata) ++p.nodataTouching;
}

// Every usable triangle of every tile through rasteriseTriangle; the
// texture error per tile into `rep` (textured tiles, samples, worst tile)
// and their sum into `texSum`. kBadInput naming a texture JPEG that cannot
// be decoded.
Status rasteriseTiles(RasterPass& p, const std::vector<TileInput>& tiles, const std::vector<Vec3>& pos,
                      const WeldedTriangles& welded, EvalReport* rep, double* texSum) {
  double texWorst = std::nan("");
  size_t triBase = 0;
  for (const auto& tile : tiles) {
    RgbImage image;
    TileTexture tex;
    if (!tile.texturePath.empty()) {
      LANDMESH_RETURN_IF_ERROR(eval::decodeJpegFile(tile.texturePath, &image));
      if (image.width > 0 && image.height > 0) tex.image = &image;
      ++rep->texturedTiles;
    }
    for (size_t f = 0; f < tile.mesh.faces.size(); ++f) {
      const size_t ti = triBase + f;
      if (!welded.usable[ti]) continue;
      const auto& w = welded.tris[ti];
      rasteriseTriangle(p, pos[w[0]], pos[w[1]], pos[w[2]], tile.mesh, tile.mesh.faces[f], tex);
    }
    if (tex.n > 0) {
      *texSum += tex.sum;
      rep->textureSamples += tex.n;
      const double m = tex.sum / static_cast<double>(tex.n);
      texWorst = std::isnan(texWorst) ? m : std::max(texWorst, m);
    }
    triBase += tile.mesh.faces.size();
  }
  rep->textureWorstTileMeanAbs = texWorst;
  return Status::ok();
}

// Coverage summaries over the sampled grid: valid pixels, those covered
// more than once, and the interior ones (8 valid neighbours) by coverage.
void summariseCoverage(const SampledDsm& dsm, const std::vector<uint16_t>& cover, EvalReport* rep) {
  for (int64_t j = 0; j < dsm.Hs; ++j)
    for (int64_t i = 0; i < dsm.Ws; ++i) {
      if (!dsm.valid(i, j)) continue;
      ++rep->validPixels;
      const uint16_t c = cover[static_cast<size_t>(j * dsm.Ws + i)];
      if (c > 1) ++rep->overlapOther;
      if (i == 0 || j == 0 || i + 1 == dsm.Ws || j + 1 == dsm.Hs) continue;
      bool interior = true;
      for (int64_t dj = -1; dj <= 1 && interior; ++dj)
        for (int64_t di = -1; di <= 1; ++di)
          if (!dsm.valid(i + di, j + dj)) {
            interior = false;
            break;
          }
      if (!interior) continue;
      ++rep->interiorPixels;
      if (c == 0) ++rep->uncovered;
      else if (c == 1) ++rep->coveredOnce;
      else ++rep->coveredTwice;
    }
}

}  // namespace

nlohmann::json EvalReport::toJson() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["tiles"] = tiles;
  j["missing_tiles"] = missingTiles;
  j["vertices"] = vertices;
  j["triangles"] = triangles;
  j["boundary_edges"] = boundaryEdges;
  j["cracks"] = cracks;
  j["non_manifold_edges"] = nonManifoldEdges;
  j["misoriented_edges"] = misorientedEdges;
  j["flipped"] = flipped;
  j["degenerate"] = degenerate;
  j["t_junctions"] = tJunctions;
  j["nodata_touching"] = nodataTouching;
  j["valid_pixels"] = validPixels;
  j["interior_pixels"] = interiorPixels;
  j["covered_once"] = coveredOnce;
  j["uncovered"] = uncovered;
  j["covered_twice"] = coveredTwice;
  j["overlap_other"] = overlapOther;
  j["error_samples"] = errorSamples;
  j["rmse"] = num(rmse);
  j["max_error"] = num(maxError);
  j["rmse_seam"] = num(rmseSeam);
  j["max_error_seam"] = num(maxErrorSeam);
  j["rmse_interior"] = num(rmseInterior);
  j["max_error_interior"] = num(maxErrorInterior);
  j["textured_tiles"] = texturedTiles;
  j["filled_pixels"] = filledPixels;
  j["rmse_filled"] = num(rmseFilled);
  j["max_error_filled"] = num(maxErrorFilled);
  j["texture_samples"] = textureSamples;
  j["texture_mean_abs"] = num(textureMeanAbs);
  j["texture_worst_tile_mean_abs"] = num(textureWorstTileMeanAbs);
  return j;
}

// The run's --fill-holes applied to the whole sampled DSM at once (no
// tiles, no windows): the filled pixels get their heights and a flag in
// `filled`. Returns how many were filled.
int64_t fillAsTheRunDid(int64_t fillHoles, SampledDsm& dsm, std::vector<uint8_t>* filled) {
  filled->clear();
  if (fillHoles <= 0) return 0;
  std::vector<float> z(dsm.z.begin(), dsm.z.end());
  filled->assign(z.size(), 0);
  const int64_t n = fillSmallHoles(z.data(), static_cast<int>(dsm.Ws), static_cast<int>(dsm.Hs),
                                   static_cast<int>(fillHoles), OpenSides{}, filled->data());
  for (std::size_t k = 0; k < z.size(); ++k)
    if ((*filled)[k]) dsm.z[k] = z[k];
  return n;
}

Status evaluateRun(const EvalOptions& options, EvalReport* out) {
  EvalReport rep;
  const fs::path dir(options.outDir);
  const fs::path reportPath = dir / "report.json";

  // report.json, the sampled DSM and the orthophoto.
  RunLayout layout;
  LANDMESH_RETURN_IF_ERROR(readRunLayout(reportPath, &layout));
  if (options.sampling > 0 && options.sampling != layout.sampling)
    return Status::badInput("sampling " + std::to_string(options.sampling) + " contradicts " + reportPath.string() +
                            " (options.sampling = " + std::to_string(layout.sampling) + ")");
  SampledDsm dsm;
  LANDMESH_RETURN_IF_ERROR(eval::readSampledDsm(options.dsmPath, layout.sampling, &dsm));
  LANDMESH_RETURN_IF_ERROR(checkLayoutAgainstDsm(options, reportPath, layout, dsm));
  std::vector<uint8_t> filled;
  rep.filledPixels = fillAsTheRunDid(options.fillHoles >= 0 ? options.fillHoles : layout.fillHoles, dsm, &filled);
  RgbImage ortho;
  const bool haveOrtho = !options.orthoPath.empty();
  if (haveOrtho) LANDMESH_RETURN_IF_ERROR(eval::readOrtho(options.orthoPath, &ortho));

  // The tiles, welded across tiles.
  std::vector<TileInput> tiles;
  LANDMESH_RETURN_IF_ERROR(readTiles(dir / "tiles", layout, &tiles));
  rep.tiles = static_cast<int64_t>(tiles.size());
  rep.missingTiles = countMissingTiles(tiles, layout);
  std::vector<Vec3> pos;
  LANDMESH_RETURN_IF_ERROR(weldVertices(tiles, &pos));
  rep.vertices = static_cast<int64_t>(pos.size());
  const double s = static_cast<double>(layout.sampling);
  const GridGeometry g{dsm, s * dsm.frame.pixelW, s * dsm.frame.pixelH};
  const WeldedTriangles welded = weldTriangles(tiles, pos, 1e-9 * g.cellW * g.cellH, &rep);
  rep.triangles = static_cast<int64_t>(welded.tris.size());

  // Topology.
  const auto boundary = boundaryEdges(welded.tris, &rep);
  rep.boundaryEdges = static_cast<int64_t>(boundary.size());
  rep.cracks = countCracks(g, pos, boundary);
  rep.tJunctions = countTJunctions(g, pos, boundary);

  // Coverage, vertical and texture error.
  RasterPass pass{g,
                  layout,
                  haveOrtho ? &ortho : nullptr,
                  seamBandFlags(dsm.Ws, layout.Cs, options.seamBand),
                  seamBandFlags(dsm.Hs, layout.Cs, options.seamBand),
                  1.37e-4 * g.cellW,
                  2.71e-4 * g.cellH,
                  std::vector<uint16_t>(static_cast<size_t>(dsm.Ws * dsm.Hs), 0),
                  std::vector<char>(static_cast<size_t>(dsm.Ws * dsm.Hs), 0),
                  {},
                  {},
                  {},
                  0,
                  filled.empty() ? nullptr : &filled,
                  {}};
  double texSum = 0;
  LANDMESH_RETURN_IF_ERROR(rasteriseTiles(pass, tiles, pos, welded, &rep, &texSum));
  rep.nodataTouching = pass.nodataTouching;
  summariseCoverage(dsm, pass.cover, &rep);

  rep.errorSamples = pass.errAll.n;
  rep.rmse = pass.errAll.rmse(), rep.maxError = pass.errAll.maxOrNan();
  rep.rmseSeam = pass.errSeam.rmse(), rep.maxErrorSeam = pass.errSeam.maxOrNan();
  rep.rmseInterior = pass.errInterior.rmse(), rep.maxErrorInterior = pass.errInterior.maxOrNan();
  rep.rmseFilled = pass.errFilled.rmse(), rep.maxErrorFilled = pass.errFilled.maxOrNan();
  rep.textureMeanAbs = rep.textureSamples ? texSum / static_cast<double>(rep.textureSamples) : std::nan("");
  *out = rep;
  return Status::ok();
}

}  // namespace landmesh
