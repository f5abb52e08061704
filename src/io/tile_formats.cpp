#include "landmesh/io/tile_formats.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace landmesh {
namespace {

void appendFixed(std::string& s, double v, int decimals) {
  char buf[64];
  if (v == 0.0) v = 0.0;  // never "-0.000"
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  s.append(buf, r.ptr);
}

void appendUint(std::string& s, uint64_t v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

constexpr int kXy = 9, kZ = 4, kUv = 7;

// Appends "x y z" with the writers' precisions (x, y: kXy; z: kZ).
void appendXyz(std::string& s, double x, double y, double z) {
  appendFixed(s, x, kXy);
  s += ' ';
  appendFixed(s, y, kXy);
  s += ' ';
  appendFixed(s, z, kZ);
}

}  // namespace

std::string formatObj(const TileMesh& mesh, const std::vector<Uv>& uv, const TileText& tile) {
  std::string s;
  s.reserve(mesh.positions.size() * 64 + mesh.triangles.size() * 40 + 256);
  s += "# landmesh " LANDMESH_VERSION " tile " + tile.name + "\n# origin ";
  appendXyz(s, tile.origin[0], tile.origin[1], tile.origin[2]);
  s += "\n# x = E - x0, y = N - y0, z = height (metres), z up\nmtllib " + tile.name + ".mtl\no " + tile.name +
       "\nusemtl " + tile.name + "\n";
  for (const Vec3& p : mesh.positions) {
    s += "v ";
    appendFixed(s, p.x, kXy);
    s += ' ';
    appendFixed(s, p.y, kXy);
    s += ' ';
    appendFixed(s, p.z, kZ);
    s += '\n';
  }
  for (const Uv& t : uv) {
    s += "vt ";
    appendFixed(s, t.u, kUv);
    s += ' ';
    appendFixed(s, t.v, kUv);
    s += '\n';
  }
  const bool textured = !uv.empty();
  for (const Tri& t : mesh.triangles) {
    s += 'f';
    for (uint32_t v : t.v) {
      s += ' ';
      appendUint(s, v + 1);
      if (textured) {
        s += '/';
        appendUint(s, v + 1);
      }
    }
    s += '\n';
  }
  return s;
}

std::string formatMtl(const TileText& tile) {
  std::string s = "# landmesh " LANDMESH_VERSION "\nnewmtl " + tile.name + "\nKa 1 1 1\n";
  if (tile.textureFile.empty()) {
    s += "Kd 0.8 0.8 0.8\nKs 0 0 0\nillum 1\n";
  } else {
    s += "Kd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " + tile.textureFile + "\n";
  }
  return s;
}

std::string formatVrmlTile(const TileMesh& mesh, const std::vector<Uv>& uv, const TileText& tile) {
  std::string s;
  s.reserve(mesh.positions.size() * 64 + mesh.triangles.size() * 32 + 512);
  s += "#VRML V2.0 utf8\n# landmesh " LANDMESH_VERSION " tile " + tile.name + "\n# origin ";
  appendXyz(s, tile.origin[0], tile.origin[1], tile.origin[2]);
  s += " (y up: x = E - x0, y = height, z = -(N - y0))\nShape {\n  appearance Appearance {\n";
  if (!tile.textureFile.empty()) {
    s += "    material Material { diffuseColor 1 1 1 }\n    texture ImageTexture { url \"" + tile.textureFile +
         "\" repeatS FALSE repeatT FALSE }\n";
  } else {
    s += "    material Material { diffuseColor 0.8 0.8 0.8 }\n";
  }
  s += "  }\n  geometry IndexedFaceSet {\n    solid FALSE\n    ccw TRUE\n    creaseAngle 0.8\n    coord Coordinate {\n      point [\n";
  for (const Vec3& p : mesh.positions) {
    s += "        ";
    appendFixed(s, p.x, kXy);
    s += ' ';
    appendFixed(s, p.z, kZ);
    s += ' ';
    appendFixed(s, 0.0 - p.y, kXy);
    s += ",\n";
  }
  s += "      ]\n    }\n";
  if (!uv.empty()) {
    s += "    texCoord TextureCoordinate {\n      point [\n";
    for (const Uv& t : uv) {
      s += "        ";
      appendFixed(s, t.u, kUv);
      s += ' ';
      appendFixed(s, t.v, kUv);
      s += ",\n";
    }
    s += "      ]\n    }\n";
  }
  s += "    coordIndex [\n";
  for (const Tri& t : mesh.triangles) {
    s += "      ";
    for (uint32_t v : t.v) {
      appendUint(s, v);
      s += ", ";
    }
    s += "-1,\n";
  }
  s += "    ]\n  }\n}\n";
  return s;
}

std::string formatVrmlScene(const std::vector<std::string>& tileNames, const SceneBounds& b, const std::string& comment) {
  std::string s = "#VRML V2.0 utf8\n# landmesh " LANDMESH_VERSION "\n# " + comment + "\n";
  // Look at the centre from the south, 40 degrees down, far enough to see it all.
  const double cx = b.width * 0.5, cz = -b.depth * 0.5, cy = (b.zmin + b.zmax) * 0.5;
  const double extent = std::max({b.width, b.depth, 1.0});
  const double angle = 0.7;  // radians below the horizon
  const double dist = extent * 1.1;
  s += "WorldInfo { title \"landmesh scene\" }\nNavigationInfo { type [ \"EXAMINE\", \"ANY\" ] headlight TRUE speed ";
  appendFixed(s, extent / 20.0, 3);
  s += " }\nViewpoint {\n  description \"overview\"\n  position ";
  appendFixed(s, cx, 3);
  s += ' ';
  appendFixed(s, cy + dist * std::sin(angle), 3);
  s += ' ';
  appendFixed(s, cz + dist * std::cos(angle), 3);
  s += "\n  orientation 1 0 0 ";
  appendFixed(s, -angle, 4);
  s += "\n  fieldOfView 0.785\n}\n";
  for (const std::string& name : tileNames) s += "Inline { url \"tiles/" + name + ".wrl\" }\n";
  return s;
}

}  // namespace landmesh
