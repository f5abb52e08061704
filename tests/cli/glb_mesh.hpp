// Reads the mesh of an uncompressed landmesh .glb back (tests only): the
// positions in the y-up frame (node translation + float offsets) and the
// triangles.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace landmesh::test {

struct GlbMesh {
  std::vector<std::array<double, 3>> positions;  // x = E - x0, y = height, z = -(N - y0)
  std::vector<std::array<uint32_t, 3>> triangles;
};

// False when the bytes are not an uncompressed single-mesh glb.
inline bool readGlbMesh(const std::string& bytes, GlbMesh* out) {
  auto u32 = [&](std::size_t at) {
    uint32_t v = 0;
    if (at + 4 <= bytes.size()) std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 28 || u32(0) != 0x46546C67u) return false;
  const uint32_t jsonLength = u32(12);
  const nlohmann::json doc = nlohmann::json::parse(bytes.substr(20, jsonLength), nullptr, false);
  if (doc.is_discarded()) return false;
  const std::size_t binAt = 20 + jsonLength + 8;
  const nlohmann::json& node = doc["nodes"][0];
  if (!node.contains("mesh")) return true;  // an empty tile
  double t[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) t[a] = node["translation"][a];
  const nlohmann::json& prim = doc["meshes"][0]["primitives"][0];
  auto view = [&](const nlohmann::json& acc, std::size_t* stride) {
    const nlohmann::json& v = doc["bufferViews"][acc["bufferView"].get<int>()];
    *stride = v.value("byteStride", 0);
    return binAt + v.value("byteOffset", std::size_t{0}) + acc.value("byteOffset", std::size_t{0});
  };
  const nlohmann::json& pos = doc["accessors"][prim["attributes"]["POSITION"].get<int>()];
  if (pos["componentType"] != 5126) return false;
  std::size_t stride = 0;
  std::size_t at = view(pos, &stride);
  if (stride == 0) stride = 12;
  for (std::size_t i = 0; i < pos["count"].get<std::size_t>(); ++i) {
    std::array<double, 3> p{};
    for (int a = 0; a < 3; ++a) {
      float f;
      std::memcpy(&f, bytes.data() + at + i * stride + 4 * a, 4);
      p[a] = t[a] + f;
    }
    out->positions.push_back(p);
  }
  const nlohmann::json& idx = doc["accessors"][prim["indices"].get<int>()];
  at = view(idx, &stride);
  const int type = idx["componentType"];
  const std::size_t size = type == 5125 ? 4 : type == 5123 ? 2 : 1;
  const std::size_t count = idx["count"];
  for (std::size_t i = 0; i + 2 < count; i += 3) {
    std::array<uint32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      uint32_t v = 0;
      std::memcpy(&v, bytes.data() + at + (i + k) * size, size);
      tri[k] = v;
    }
    out->triangles.push_back(tri);
  }
  return true;
}

}  // namespace landmesh::test
