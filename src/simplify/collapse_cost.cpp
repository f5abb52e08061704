#include "landmesh/simplify/collapse_cost.hpp"

#include <algorithm>
#include <cmath>

namespace landmesh {
namespace {

// The plane of triangle (a, b, c) (local coordinates) as a quadric weighted
// by a third of its area, and that weight; false for a degenerate triangle.
bool thirdAreaPlane(const Vec3& a, const Vec3& b, const Vec3& c, Quadric* plane, double* weight) {
  const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
  const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
  const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 0)) return false;
  const double mx = nx / len, my = ny / len, mz = nz / len;
  const double d = -(mx * a.x + my * a.y + mz * a.z);
  *weight = len / 6.0;
  *plane = Quadric{};
  plane->addPlane(mx, my, mz, d, *weight);
  return true;
}

}  // namespace

CollapseCost::CollapseCost(const TileMesh& mesh, const Vec3& origin, bool useColor, double colorWeight)
    : origin_(origin), useColor_(useColor), colorWeight2_(colorWeight * colorWeight) {
  const std::size_t n = mesh.positions.size();
  quadric_.assign(n, Quadric{});
  color_.assign(n, ColorMoments{});
  std::vector<double> weight(useColor_ ? n : 0, 0.0);
  for (const Tri& t : mesh.triangles) {
    Quadric plane;
    double w;
    if (!thirdAreaPlane(local(mesh.positions[t.v[0]]), local(mesh.positions[t.v[1]]), local(mesh.positions[t.v[2]]),
                        &plane, &w))
      continue;
    for (uint32_t v : t.v) {
      quadric_[v] += plane;
      if (useColor_) weight[v] += w;
    }
  }
  for (uint32_t v = 0; v < weight.size(); ++v) {
    if (!(weight[v] > 0)) continue;
    const double w = weight[v];
    const Rgb& rgb = mesh.colors[v];
    ColorMoments& m = color_[v];
    m.w += w;
    m.s0 += w * rgb.r;
    m.s1 += w * rgb.g;
    m.s2 += w * rgb.b;
    m.ss += w * (double(rgb.r) * rgb.r + double(rgb.g) * rgb.g + double(rgb.b) * rgb.b);
  }
}

CollapseCost::Edge CollapseCost::edge(uint32_t a, uint32_t b) const {
  Edge e;
  e.q = quadric_[a] + quadric_[b];
  if (useColor_) {
    // Area-weighted sum of squared colour deviations from the mean of a + b.
    const ColorMoments &ma = color_[a], &mb = color_[b];
    const double w = ma.w + mb.w;
    double err = 0;
    if (w > 0) {
      const double s0 = ma.s0 + mb.s0, s1 = ma.s1 + mb.s1, s2 = ma.s2 + mb.s2;
      err = std::max(0.0, ma.ss + mb.ss - (s0 * s0 + s1 * s1 + s2 * s2) / w);
    }
    e.color = colorWeight2_ * err;
  }
  return e;
}

double CollapseCost::at(const Edge& e, const Vec3& pos) const {
  const Vec3 l = local(pos);
  double c = e.q.eval(l.x, l.y, l.z);
  if (useColor_) c += e.color;
  return c;
}

bool CollapseCost::optimum(const Edge& e, Vec3* pos) const {
  double x, y, z;
  if (!e.q.minimizer(&x, &y, &z)) return false;
  *pos = {x + origin_.x, y + origin_.y, z + origin_.z};
  return true;
}

void CollapseCost::merge(uint32_t kept, uint32_t removed) {
  quadric_[kept] += quadric_[removed];
  ColorMoments& k = color_[kept];
  const ColorMoments& r = color_[removed];
  k.w += r.w;
  k.s0 += r.s0;
  k.s1 += r.s1;
  k.s2 += r.s2;
  k.ss += r.ss;
}

Rgb CollapseCost::color(uint32_t v, const Rgb& fallback) const {
  const ColorMoments& m = color_[v];
  if (!useColor_ || !(m.w > 0)) return fallback;
  return {static_cast<float>(m.s0 / m.w), static_cast<float>(m.s1 / m.w), static_cast<float>(m.s2 / m.w)};
}

}  // namespace landmesh
