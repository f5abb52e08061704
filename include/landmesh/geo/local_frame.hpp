// Local east-north-up frames on the WGS 84 ellipsoid, and the rigid maps
// between them and earth-centred, earth-fixed (ECEF, EPSG:4978) coordinates.
//
// Kernels over plain doubles (metres): no PROJ, nothing throws. They place
// 3D Tiles: every tile carries the frame at its centre, and its vertices
// (whose exact ECEF positions come from PROJ, geo/georeference.hpp) are
// expressed in that frame. A frame is exactly orthonormal (built in
// doubles), so a vertex expressed in it and taken back to ECEF lands where
// it was, up to double rounding (nanometres); the frame's orientation only
// decides how tight the bounding boxes are, not where vertices land.
#pragma once

#include <array>

#include "landmesh/core/mesh.hpp"

namespace landmesh {

// WGS 84 (EPSG:7030): semi-major axis and flattening.
inline constexpr double kWgs84A = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;

// A right-handed orthonormal frame: its origin and its axes, in ECEF metres.
struct LocalFrame {
  Vec3 origin;
  Vec3 east{1, 0, 0}, north{0, 1, 0}, up{0, 0, 1};
};

// The east-north-up frame at `origin` (ECEF metres): up is the gradient
// of the WGS 84 ellipsoid's equation at the point, (x/a^2, y/a^2, z/b^2)
// normalised: on the ellipsoid exactly its geodetic normal, and within
// 10 km of it within 1e-5 rad of the geodetic normal (the frame's tilt only
// decides how tight boxes are). East is horizontal, along increasing
// longitude; north = up x east. On the polar axis, where east is
// undefined, east is +y.
LocalFrame eastNorthUpAt(const Vec3& origin);

// The point `ecef` (ECEF metres) in frame f's coordinates (metres along
// east, north, up from its origin), and back.
Vec3 toLocal(const LocalFrame& f, const Vec3& ecef);
Vec3 toEcef(const LocalFrame& f, const Vec3& local);

// Column-major 4 x 4 matrices (the order of 3D Tiles' `transform`).
using Matrix4 = std::array<double, 16>;

// The map from frame f's coordinates to ECEF.
Matrix4 frameToEcef(const LocalFrame& f);

// The map from `child`'s coordinates to `parent`'s: inverse(frameToEcef(parent))
// * frameToEcef(child), computed directly (the rotation parent^T child and
// the translation parent^T (child.origin - parent.origin)). This is a child
// tile's `transform` in 3D Tiles, whose transforms compose from the root.
Matrix4 relativeTransform(const LocalFrame& parent, const LocalFrame& child);

// m applied to the point p.
Vec3 applyTransform(const Matrix4& m, const Vec3& p);

// Geodetic longitude, latitude (degrees) and ellipsoidal height (metres)
// of an ECEF point on WGS 84 (iterated to below 1e-12 rad and 1e-6 m);
// used for messages and reports, never for placement.
struct Geodetic {
  double lonDeg = 0, latDeg = 0, height = 0;
};
Geodetic ecefToGeodetic(const Vec3& ecef);

}  // namespace landmesh
