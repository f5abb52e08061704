// Step 5 of the method: mesh merge of two cut neighbour tiles.
//
// Paper: Liu et al., "... large-scale 3D city models from aerial DSM and
// orthophoto", section III.E and Figure 5 (stitch-to-point when the stitched
// point is a corner or closer than a threshold, else stitch-to-edge by
// projection and edge split; then the same for the other side's unstitched
// vertices). Differences from the paper, all for determinism and validity:
//   - the merge is computed once, as a pure function of the two extracted
//     sides, and each tile then applies the same list (so both tiles hold the
//     same doubles: no crack, no T-junction), see stitch_seam.hpp;
//   - the reference side (west / north) keeps its points and its height
//     profile; the moved side's points that are not stitched to a reference
//     point keep their place along the line and take the reference profile's
//     height; the reverse pass inserts the reference's unstitched points into
//     the moved side's boundary edges (stitch-to-edge, at the same place);
//   - a stitch-to-point only happens inside the moved vertex's slide
//     interval (no triangle flips or collapses seen from above), otherwise it
//     becomes a stitch-to-edge;
//   - stitching only happens where both sides have data (runs of connected
//     boundary points overlap); points next to nodata stay as they are.
// Seam ends (core corners, ends on the raster hull) are pinned to heights
// interpolated from the sampled grid, which all tiles around them share.
#include "landmesh/stitch/stitch_seam.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

namespace landmesh {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

uint64_t edgeKey(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return uint64_t{a} << 32 | b;
}

// Vertices of `mesh` used by a triangle and lying exactly on `line`, sorted
// by (coordinate along the line, vertex index).
std::vector<uint32_t> sortedLineVertices(const TileMesh& mesh, const SeamLine& line) {
  std::vector<char> used(mesh.positions.size(), 0);
  for (const Tri& t : mesh.triangles)
    for (uint32_t v : t.v) used[v] = 1;
  std::vector<uint32_t> out;
  for (uint32_t v = 0; v < mesh.positions.size(); ++v)
    if (used[v] && line.contains(mesh.positions[v])) out.push_back(v);
  std::sort(out.begin(), out.end(), [&](uint32_t a, uint32_t b) {
    const double ta = line.along(mesh.positions[a]), tb = line.along(mesh.positions[b]);
    return ta != tb ? ta < tb : a < b;
  });
  return out;
}

// Per vertex of `mesh`: 1 for the line's vertices `verts` (sortedLineVertices), else 0.
std::vector<char> lineFlags(const TileMesh& mesh, const std::vector<uint32_t>& verts) {
  std::vector<char> onLine(mesh.positions.size(), 0);
  for (uint32_t v : verts) onLine[v] = 1;
  return onLine;
}

// Only a triangle with two vertices on the line can have an edge on it:
// the others are passed over without hashing their edges.
bool twoOnLine(const Tri& t, const std::vector<char>& onLine) {
  return onLine[t.v[0]] + onLine[t.v[1]] + onLine[t.v[2]] >= 2;
}

// Undirected edges of the mesh with both ends on the line (onLine: lineFlags).
std::unordered_set<uint64_t> lineEdges(const TileMesh& mesh, const std::vector<char>& onLine) {
  std::unordered_set<uint64_t> edges;
  for (const Tri& t : mesh.triangles)
    if (twoOnLine(t, onLine))
      for (int k = 0; k < 3; ++k)
        if (onLine[t.v[k]] && onLine[t.v[(k + 1) % 3]]) edges.insert(edgeKey(t.v[k], t.v[(k + 1) % 3]));
  return edges;
}

// For every vertex v with needed[v]: true when it is an end of an edge used
// by exactly one triangle (others: false). Counts only the edges at needed
// vertices (a seam's neighbourhood, not the whole mesh).
std::vector<char> boundaryVertices(const TileMesh& mesh, const std::vector<char>& needed) {
  std::unordered_map<uint64_t, int> count;
  for (const Tri& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
      if (needed[a] || needed[b]) ++count[edgeKey(a, b)];
    }
  std::vector<char> boundary(mesh.positions.size(), 0);
  for (const auto& [key, n] : count) {
    if (n != 1) continue;
    const auto a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
    if (needed[a]) boundary[a] = 1;
    if (needed[b]) boundary[b] = 1;
  }
  return boundary;
}

// Narrows [lo, hi] so that triangle (p, a, b) (counter-clockwise, p on the
// line) keeps >= kSlideMinAreaRatio of its area while p slides along the
// line. Returns false when p must not slide at all (degenerate triangle).
bool narrowSlide(const SeamLine& line, const Vec3& p, const Vec3& a, const Vec3& b, double& lo, double& hi) {
  const double f0 = orient2d(p, a, b);
  if (!(f0 > 0.0)) return false;
  // orient2d is linear in p's coordinate along the line, with this slope.
  const double slope = line.vertical ? b.x - a.x : a.y - b.y;
  const double t0 = line.along(p);
  const double room = (1.0 - kSlideMinAreaRatio) * f0;
  if (slope > 0.0) lo = std::max(lo, t0 - room / slope);
  if (slope < 0.0) hi = std::min(hi, t0 + room / -slope);
  return true;
}

// Slide intervals of the sorted line vertices (see SeamPoint).
void computeSlides(const TileMesh& mesh, const SeamLine& line, const std::vector<uint32_t>& verts,
                   std::vector<SeamPoint>& points) {
  std::vector<uint32_t> slot(mesh.positions.size(), kNone);
  for (uint32_t i = 0; i < verts.size(); ++i) slot[verts[i]] = i;
  std::vector<char> frozen(points.size(), 0), nudgeOnly(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool runEnd = i == 0 || !points[i - 1].connectedToNext || !points[i].connectedToNext;
    frozen[i] = runEnd;
    const double t = line.along(points[i].position);
    points[i].slideMin = i > 0 ? line.along(points[i - 1].position) : t;
    points[i].slideMax = i + 1 < points.size() ? line.along(points[i + 1].position) : t;
  }
  // Whether the other corners of the sliding points' triangles are boundary
  // vertices.
  std::vector<char> needed(mesh.positions.size(), 0);
  for (const Tri& tri : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t s = slot[tri.v[k]];
      if (s != kNone && !frozen[s]) needed[tri.v[(k + 1) % 3]] = needed[tri.v[(k + 2) % 3]] = 1;
    }
  const std::vector<char> boundary = boundaryVertices(mesh, needed);
  for (const Tri& tri : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t s = slot[tri.v[k]];
      if (s == kNone || frozen[s]) continue;
      const Vec3& p = mesh.positions[tri.v[k]];
      const Vec3& a = mesh.positions[tri.v[(k + 1) % 3]];
      const Vec3& b = mesh.positions[tri.v[(k + 2) % 3]];
      // A boundary vertex off the line may be moved or split by another seam:
      // slide by a nudge only (removes near-duplicate seam points).
      nudgeOnly[s] |= (boundary[tri.v[(k + 1) % 3]] && !line.contains(a)) ||
                      (boundary[tri.v[(k + 2) % 3]] && !line.contains(b));
      if (!narrowSlide(line, p, a, b, points[s].slideMin, points[s].slideMax)) frozen[s] = 1;
    }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double t = line.along(points[i].position);
    if (nudgeOnly[i]) {
      points[i].slideMin = std::max(points[i].slideMin, t - kNearBoundaryNudge);
      points[i].slideMax = std::min(points[i].slideMax, t + kNearBoundaryNudge);
    }
    if (frozen[i] || !(points[i].slideMin <= t && t <= points[i].slideMax)) points[i].slideMin = points[i].slideMax = t;
  }
}

// Index (from `begin`) of the value of sorted [begin, end) nearest to t;
// ties go to the lower one. The range must not be empty.
std::size_t nearestIndex(const double* begin, const double* end, double t) {
  const std::size_t n = static_cast<std::size_t>(end - begin);
  const std::size_t hi = static_cast<std::size_t>(std::lower_bound(begin, end, t) - begin);
  if (hi == 0) return 0;
  if (hi == n) return hi - 1;
  return t - begin[hi - 1] <= begin[hi] - t ? hi - 1 : hi;
}
std::size_t nearestIndex(const std::vector<double>& ts, double t) {
  return nearestIndex(ts.data(), ts.data() + ts.size(), t);
}

// The line's direction inferred from the points themselves: on a vertical
// line every point has the same x (bitwise).
bool inferVertical(const std::vector<SeamPoint>& a, const std::vector<SeamPoint>& b) {
  const SeamPoint* first = !a.empty() ? &a.front() : !b.empty() ? &b.front() : nullptr;
  if (first == nullptr) return true;
  for (const auto* side : {&a, &b})
    for (const SeamPoint& p : *side)
      if (p.position.x != first->position.x) return false;
  return true;
}

// One side of a seam as seen by mergeSeam: coordinates along the line and
// the runs of connected points.
struct SideView {
  std::vector<double> t;
  std::vector<uint32_t> run;                       // run index per point
  std::vector<std::pair<uint32_t, uint32_t>> runs;  // first, last point per run

  SideView(const std::vector<SeamPoint>& pts, bool vertical) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      t.push_back(vertical ? pts[i].position.y : pts[i].position.x);
      if (i == 0 || !pts[i - 1].connectedToNext) runs.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(i)});
      runs.back().second = static_cast<uint32_t>(i);
      run.push_back(static_cast<uint32_t>(runs.size() - 1));
    }
  }
  bool isRunEnd(std::size_t i) const { return runs[run[i]].first == i || runs[run[i]].second == i; }
  // The run whose closed extent contains x, or kNone (runs are sorted).
  uint32_t runContaining(double x) const {
    const auto it = std::upper_bound(runs.begin(), runs.end(), x,
                                     [&](double v, const std::pair<uint32_t, uint32_t>& r) { return v < t[r.first]; });
    if (it == runs.begin()) return kNone;
    const uint32_t r = static_cast<uint32_t>(it - runs.begin()) - 1;
    return x <= t[runs[r].second] ? r : kNone;
  }
};

// Height of the reference polyline at `x`, strictly inside run `r`'s extent:
// linear on the edge containing it, interpolated from the edge's lower end.
double referenceHeight(const std::vector<SeamPoint>& ref, const SideView& view, uint32_t r, double x) {
  const auto begin = view.t.begin() + view.runs[r].first, end = view.t.begin() + view.runs[r].second + 1;
  const std::size_t j = static_cast<std::size_t>(std::upper_bound(begin, end, x) - view.t.begin()) - 1;
  if (view.t[j] == x) return ref[j].position.z;
  const double f = (x - view.t[j]) / (view.t[j + 1] - view.t[j]);
  return ref[j].position.z + f * (ref[j + 1].position.z - ref[j].position.z);
}

// What happens to one moved point.
struct MovedFate {
  uint32_t target = kNone;  // reference point it becomes, or kNone: own entry
  Vec3 entry;               // its merged position when target == kNone
};

// Nearest reference point of run `r` to x (ties: the lower one).
uint32_t nearestInRun(const SideView& ref, uint32_t r, double x) {
  const double* base = ref.t.data();
  return ref.runs[r].first +
         static_cast<uint32_t>(nearestIndex(base + ref.runs[r].first, base + ref.runs[r].second + 1, x));
}

}  // namespace

std::vector<SeamPoint> extractSeamSide(const TileMesh& mesh, const SeamLine& line) {
  const std::vector<uint32_t> verts = sortedLineVertices(mesh, line);
  const std::unordered_set<uint64_t> edges = lineEdges(mesh, lineFlags(mesh, verts));
  std::vector<SeamPoint> points(verts.size());
  for (std::size_t i = 0; i < verts.size(); ++i) {
    points[i].position = mesh.positions[verts[i]];
    points[i].connectedToNext = i + 1 < verts.size() && edges.count(edgeKey(verts[i], verts[i + 1])) != 0;
  }
  computeSlides(mesh, line, verts, points);
  return points;
}

std::vector<Vec3> mergeSeam(const std::vector<SeamPoint>& reference, const std::vector<SeamPoint>& moved,
                            const StitchOptions& options) {
  const bool vertical = inferVertical(reference, moved);
  const SideView ref(reference, vertical), mov(moved, vertical);
  std::vector<char> claimed(reference.size(), 0);
  std::vector<MovedFate> fate(moved.size());

  // 1. Points at a reference coordinate are that reference point: exactly,
  //    or within the rounding of two cuts of the same edge (a run end where
  //    a hole outline crosses the line is computed in each tile from that
  //    tile's end points of the edge, which may differ by a straight
  //    outline's simplification; run ends never slide).
  for (std::size_t i = 0; i < moved.size(); ++i) {
    if (ref.t.empty()) break;
    const uint32_t j = static_cast<uint32_t>(nearestIndex(ref.t, mov.t[i]));
    const bool exact = ref.t[j] == mov.t[i];
    if (exact || (std::abs(ref.t[j] - mov.t[i]) <= kSameAlongTolerance * std::max(1.0, std::abs(mov.t[i])) &&
                  !claimed[j])) {
      fate[i].target = j;
      claimed[j] = 1;
    }
  }
  // 2. Stitch-to-point (Figure 5's test, within the slide interval, keeping
  //    the moved points' order) or stitch-to-edge, in order along the line.
  double lastT = -INFINITY;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    if (fate[i].target != kNone) {
      lastT = mov.t[i];
      continue;
    }
    const double t = mov.t[i];
    const uint32_t r = ref.runContaining(t);
    fate[i].entry = moved[i].position;
    if (r == kNone) {  // in a gap of the reference: stays as it is
      lastT = t;
      continue;
    }
    const uint32_t j = nearestInRun(ref, r, t);
    const double tj = ref.t[j];
    const bool wanted = std::abs(tj - t) < options.epsilon || ref.isRunEnd(j);
    const bool reachable = !mov.isRunEnd(i) && moved[i].slideMin <= tj && tj <= moved[i].slideMax && tj > lastT &&
                           (i == 0 || tj > mov.t[i - 1]) && (i + 1 == moved.size() || tj < mov.t[i + 1]);
    if (wanted && reachable && !claimed[j]) {
      fate[i].target = j;
      claimed[j] = 1;
      lastT = tj;
    } else {
      fate[i].entry.z = referenceHeight(reference, ref, r, t);
      lastT = t;
    }
  }
  // 3. The seam: every reference point plus the moved points' own entries.
  //    applySeam() finds a vertex's target as the nearest seam point; a
  //    stitch-to-point whose target is not the nearest becomes a
  //    stitch-to-edge (its neighbours' order is unchanged), until stable.
  std::vector<Vec3> merged;
  for (bool changed = true; changed;) {
    merged.clear();
    for (const SeamPoint& p : reference) merged.push_back(p.position);
    for (const MovedFate& f : fate)
      if (f.target == kNone) merged.push_back(f.entry);
    std::sort(merged.begin(), merged.end(),
              [&](const Vec3& a, const Vec3& b) { return (vertical ? a.y < b.y : a.x < b.x); });
    std::vector<double> ts;
    for (const Vec3& p : merged) ts.push_back(vertical ? p.y : p.x);
    changed = false;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      if (fate[i].target == kNone || ts[nearestIndex(ts, mov.t[i])] == ref.t[fate[i].target]) continue;
      const uint32_t r = ref.runContaining(mov.t[i]);
      fate[i].entry = moved[i].position;
      fate[i].entry.z = referenceHeight(reference, ref, r, mov.t[i]);
      fate[i].target = kNone;
      changed = true;
    }
  }
  return merged;
}

void applySeam(TileMesh& mesh, const SeamLine& line, const std::vector<Vec3>& merged) {
  if (merged.empty()) return;
  const std::vector<uint32_t> verts = sortedLineVertices(mesh, line);
  if (verts.empty()) return;
  const std::vector<char> onLine = lineFlags(mesh, verts);
  const std::unordered_set<uint64_t> edges = lineEdges(mesh, onLine);
  std::vector<double> ts;
  for (const Vec3& p : merged) ts.push_back(line.along(p));

  // 1. Every own point becomes its seam point (the nearest one).
  std::vector<std::size_t> seamIndex(verts.size());
  std::vector<double> oldT(verts.size());
  for (std::size_t i = 0; i < verts.size(); ++i) {
    oldT[i] = line.along(mesh.positions[verts[i]]);
    seamIndex[i] = nearestIndex(ts, oldT[i]);
    mesh.positions[verts[i]] = merged[seamIndex[i]];
  }
  // 2. Split each boundary edge on the line at the seam points inside it.
  std::unordered_map<uint64_t, std::vector<uint32_t>> splits;  // edge -> new vertices, ascending
  for (std::size_t i = 0; i + 1 < verts.size(); ++i) {
    if (!edges.count(edgeKey(verts[i], verts[i + 1]))) continue;
    const std::size_t lo = seamIndex[i], hi = seamIndex[i + 1];
    if (hi <= lo + 1) continue;
    std::vector<uint32_t> added;
    for (std::size_t k = lo + 1; k < hi; ++k) {
      added.push_back(static_cast<uint32_t>(mesh.positions.size()));
      mesh.positions.push_back(merged[k]);
      if (mesh.hasColors()) {
        const Rgb ca = mesh.colors[verts[i]], cb = mesh.colors[verts[i + 1]];
        const float f = static_cast<float>((ts[k] - ts[lo]) / (ts[hi] - ts[lo]));
        mesh.colors.push_back({ca.r + f * (cb.r - ca.r), ca.g + f * (cb.g - ca.g), ca.b + f * (cb.b - ca.b)});
      }
    }
    splits.emplace(edgeKey(verts[i], verts[i + 1]), std::move(added));
  }
  if (splits.empty()) return;
  // 3. Fan each triangle on a split edge from its opposite vertex.
  std::vector<Tri> out;
  out.reserve(mesh.triangles.size() + 2 * splits.size());
  for (const Tri& tri : mesh.triangles) {
    if (!twoOnLine(tri, onLine)) {
      out.push_back(tri);
      continue;
    }
    int k = 0;
    const std::vector<uint32_t>* added = nullptr;
    for (; k < 3 && added == nullptr; ++k) {
      const auto it = splits.find(edgeKey(tri.v[k], tri.v[(k + 1) % 3]));
      if (it != splits.end()) added = &it->second;
    }
    if (added == nullptr) {
      out.push_back(tri);
      continue;
    }
    --k;
    const uint32_t p = tri.v[k], q = tri.v[(k + 1) % 3], c = tri.v[(k + 2) % 3];
    // `added` runs from the lower to the higher end of the edge.
    const bool ascending = line.along(mesh.positions[p]) < line.along(mesh.positions[q]);
    uint32_t prev = p;
    for (std::size_t n = 0; n < added->size(); ++n) {
      const uint32_t v = ascending ? (*added)[n] : (*added)[added->size() - 1 - n];
      out.push_back({{prev, v, c}});
      prev = v;
    }
    out.push_back({{prev, q, c}});
  }
  mesh.triangles = std::move(out);
}

namespace {

// Columns (or rows) and weights to interpolate at coordinate x from sorted
// pixel centres `cs` (ascending when `ascending`): the centre itself when x
// is one, else the two around it. Empty when x is outside.
std::vector<std::pair<int, double>> bracket(const std::vector<double>& cs, bool ascending, double x) {
  const int n = static_cast<int>(cs.size());
  for (int i = 0; i < n; ++i)
    if (cs[i] == x) return {{i, 1.0}};
  for (int i = 0; i + 1 < n; ++i) {
    const double a = cs[i], b = cs[i + 1];
    const bool inside = ascending ? (a < x && x < b) : (b < x && x < a);
    if (!inside) continue;
    const double f = (x - a) / (b - a);
    return {{i, 1.0 - f}, {i + 1, f}};
  }
  return {};
}

// Height of the sampled grid at (x, y): bilinear (or linear, on a row or
// column of centres) over the valid surrounding pixel centres, weights
// renormalised; summed north to south, west to east. NaN when none is valid.
double gridHeight(const HeightGrid& grid, double x, double y) {
  const auto cols = bracket(grid.xs, true, x), rows = bracket(grid.ys, false, y);
  double sum = 0, weight = 0;
  for (const auto& [row, wy] : rows)
    for (const auto& [col, wx] : cols) {
      if (!grid.valid(col, row) || wx * wy == 0.0) continue;
      sum += wx * wy * static_cast<double>(grid.at(col, row));
      weight += wx * wy;
    }
  return weight > 0 ? sum / weight : NAN;
}

}  // namespace

void pinSeamEnds(TileMesh& mesh, const HeightGrid& grid, const Rect& core, const CutSides& sides) {
  if (grid.width <= 0 || grid.height <= 0) return;
  // Ends of the vertical cut lines (along y) and horizontal ones (along x).
  const double yLow = sides.south ? core.ymin : grid.ys.back(), yHigh = sides.north ? core.ymax : grid.ys.front();
  const double xLow = sides.west ? core.xmin : grid.xs.front(), xHigh = sides.east ? core.xmax : grid.xs.back();
  std::vector<std::pair<double, double>> ends;
  for (const auto& [cut, x] : {std::pair{sides.west, core.xmin}, std::pair{sides.east, core.xmax}})
    if (cut) ends.insert(ends.end(), {{x, yLow}, {x, yHigh}});
  for (const auto& [cut, y] : {std::pair{sides.north, core.ymax}, std::pair{sides.south, core.ymin}})
    if (cut) ends.insert(ends.end(), {{xLow, y}, {xHigh, y}});
  for (Vec3& p : mesh.positions)
    for (const auto& [x, y] : ends) {
      if (p.x != x || p.y != y) continue;
      const double z = gridHeight(grid, x, y);
      if (!std::isnan(z)) p.z = z;
      break;
    }
}

}  // namespace landmesh
