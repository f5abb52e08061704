// East-north-up frames on WGS 84: see include/landmesh/geo/local_frame.hpp.
#include "landmesh/geo/local_frame.hpp"

#include <cmath>

namespace landmesh {
namespace {

double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

Vec3 normalised(const Vec3& v) {
  const double n = std::sqrt(dot(v, v));
  return n > 0 ? Vec3{v.x / n, v.y / n, v.z / n} : Vec3{0, 0, 1};
}

}  // namespace

LocalFrame eastNorthUpAt(const Vec3& origin) {
  const double a2 = kWgs84A * kWgs84A;
  const double b = kWgs84A * (1.0 - kWgs84F), b2 = b * b;
  LocalFrame f;
  f.origin = origin;
  f.up = normalised({origin.x / a2, origin.y / a2, origin.z / b2});
  const double rho = std::hypot(origin.x, origin.y);
  f.east = rho > 0 ? Vec3{-origin.y / rho, origin.x / rho, 0.0} : Vec3{0, 1, 0};
  // up and east are orthogonal (east has no z, and is orthogonal to the
  // horizontal part of up), so their cross product is already a unit vector;
  // normalising again only removes rounding.
  f.north = normalised(cross(f.up, f.east));
  return f;
}

Vec3 toLocal(const LocalFrame& f, const Vec3& p) {
  const Vec3 d{p.x - f.origin.x, p.y - f.origin.y, p.z - f.origin.z};
  return {dot(d, f.east), dot(d, f.north), dot(d, f.up)};
}

Vec3 toEcef(const LocalFrame& f, const Vec3& l) {
  return {f.origin.x + f.east.x * l.x + f.north.x * l.y + f.up.x * l.z,
          f.origin.y + f.east.y * l.x + f.north.y * l.y + f.up.y * l.z,
          f.origin.z + f.east.z * l.x + f.north.z * l.y + f.up.z * l.z};
}

Matrix4 frameToEcef(const LocalFrame& f) {
  return {f.east.x,   f.east.y,   f.east.z,   0, f.north.x, f.north.y, f.north.z, 0,
          f.up.x,     f.up.y,     f.up.z,     0, f.origin.x, f.origin.y, f.origin.z, 1};
}

Matrix4 relativeTransform(const LocalFrame& parent, const LocalFrame& child) {
  // Columns: the child's axes and origin in the parent's coordinates.
  const Vec3 axes[3] = {child.east, child.north, child.up};
  Matrix4 m{};
  for (int c = 0; c < 3; ++c) {
    m[4 * c + 0] = dot(axes[c], parent.east);
    m[4 * c + 1] = dot(axes[c], parent.north);
    m[4 * c + 2] = dot(axes[c], parent.up);
  }
  const Vec3 t = toLocal(parent, child.origin);
  m[12] = t.x, m[13] = t.y, m[14] = t.z, m[15] = 1;
  return m;
}

Vec3 applyTransform(const Matrix4& m, const Vec3& p) {
  return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
          m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

Geodetic ecefToGeodetic(const Vec3& p) {
  constexpr double kPi = 3.14159265358979323846;
  const double e2 = kWgs84F * (2.0 - kWgs84F);
  const double rho = std::hypot(p.x, p.y);
  Geodetic g;
  g.lonDeg = std::atan2(p.y, p.x) * 180.0 / kPi;
  double lat = std::atan2(p.z, rho * (1.0 - e2)), h = 0;
  for (int i = 0; i < 20; ++i) {
    const double s = std::sin(lat), n = kWgs84A / std::sqrt(1.0 - e2 * s * s);
    const double c = std::cos(lat);
    // Away from the poles h from rho, near them from z (both exact at convergence).
    h = std::abs(c) > 1e-3 ? rho / c - n : p.z / s - n * (1.0 - e2);
    const double next = std::atan2(p.z, rho * (1.0 - e2 * n / (n + h)));
    const bool done = std::abs(next - lat) < 1e-14;
    lat = next;
    if (done) break;
  }
  g.latDeg = lat * 180.0 / kPi;
  g.height = h;
  return g;
}

}  // namespace landmesh
