// A small, strict Wavefront OBJ reader for the evaluator (private to eval/).
//
// Reads what landmesh's writer emits and what a user's tool would accept:
// `v x y z`, `vt u v`, `f` with `a`, `a/t`, `a/t/n` or `a//n` corners
// (1-based, negative = relative), polygons fan-triangulated, `mtllib`,
// `usemtl` (ignored), `# origin x0 y0 z0`. Other lines are skipped.
// Numbers go through std::from_chars on the whole file read at once.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "landmesh/core/mesh.hpp"
#include "landmesh/core/status.hpp"

namespace landmesh::eval {

struct ObjFace {
  uint32_t v[3] = {0, 0, 0};   // 0-based into positions
  int32_t vt[3] = {-1, -1, -1};  // 0-based into uvs, -1 when the corner has none
  bool hasUv() const { return vt[0] >= 0 && vt[1] >= 0 && vt[2] >= 0; }
};

struct ObjMesh {
  std::vector<Vec3> positions;
  std::vector<std::array<double, 2>> uvs;
  std::vector<ObjFace> faces;
  std::string mtllib;                    // as written (relative to the OBJ's folder), empty if none
  std::optional<std::array<double, 3>> origin;  // from a `# origin` comment
};

// Parses `path`. kBadInput naming the file and line for an unreadable file,
// a malformed number or an index out of range.
Status readObj(const std::string& path, ObjMesh* out);

// Parses OBJ text (`name` is used in messages). Exposed for tests.
Status parseObj(const std::string& text, const std::string& name, ObjMesh* out);

// The `map_Kd` file of an MTL (as written, relative to the MTL's folder), or
// empty when there is none. kBadInput naming the file when it cannot be read.
Status readMtlTexture(const std::string& path, std::string* texture);

// Reads a whole file into `text`; kBadInput naming it on failure.
Status readWholeFile(const std::string& path, std::string* text);

}  // namespace landmesh::eval
