// glTF 2.0 binary writer: see include/landmesh/io/gltf_writer.hpp for the
// frame and texture contracts. GLB layout (glTF 2.0 section 4.4): 12-byte
// header, JSON chunk padded with spaces, BIN chunk padded with zeros, both
// to 4 bytes.
#include "landmesh/io/gltf_writer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#if LANDMESH_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif

namespace landmesh {
namespace {

using nlohmann::json;

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;
constexpr int kFloat = 5126, kUnsignedShort = 5123, kShort = 5122, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kLinear = 9729, kLinearMipmapLinear = 9987, kClampToEdge = 33071;
constexpr const char* kQuantization = "KHR_mesh_quantization";
constexpr const char* kMeshopt = "EXT_meshopt_compression";

void padTo4(std::string& s, char fill) {
  while (s.size() % 4 != 0) s.push_back(fill);
}

void appendU32(std::string& s, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // GLB is little-endian, as every platform landmesh builds on
  s.append(b, 4);
}

// Collects the binary chunk and the bufferViews that point into it. With
// meshopt, vertex and index views are encoded into buffer 0 and point at an
// empty fallback buffer 1, as EXT_meshopt_compression prescribes.
class BinaryBuilder {
 public:
  explicit BinaryBuilder(bool meshopt) : meshopt_(meshopt) {}

  // A view of plain bytes (image data): never compressed.
  int addRaw(const void* data, size_t bytes) {
    json v = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    bin_.append(static_cast<const char*>(data), bytes);
    padTo4(bin_, '\0');
    return push(std::move(v));
  }

  // A vertex stream of `count` elements of `stride` bytes (a multiple of 4).
  int addVertices(const std::vector<uint8_t>& data, size_t count, size_t stride) {
#if LANDMESH_HAVE_MESHOPTIMIZER
    if (meshopt_) {
      std::vector<uint8_t> enc(meshopt_encodeVertexBufferBound(count, stride));
      enc.resize(meshopt_encodeVertexBuffer(enc.data(), enc.size(), data.data(), count, stride));
      return addCompressed(enc, data.size(), count, stride, "ATTRIBUTES", kArrayBuffer);
    }
#endif
    json v = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", data.size()}, {"byteStride", stride},
              {"target", kArrayBuffer}};
    bin_.append(reinterpret_cast<const char*>(data.data()), data.size());
    padTo4(bin_, '\0');
    return push(std::move(v));
  }

  // Triangle indices, written as uint16 (indexSize 2) or uint32 (4).
  int addIndices(const std::vector<uint32_t>& indices, size_t vertexCount, size_t indexSize) {
    const size_t rawBytes = indices.size() * indexSize;
#if LANDMESH_HAVE_MESHOPTIMIZER
    if (meshopt_) {
      std::vector<uint8_t> enc(meshopt_encodeIndexBufferBound(indices.size(), vertexCount));
      enc.resize(meshopt_encodeIndexBuffer(enc.data(), enc.size(), indices.data(), indices.size()));
      return addCompressed(enc, rawBytes, indices.size(), indexSize, "TRIANGLES", kElementArrayBuffer);
    }
#else
    (void)vertexCount;
#endif
    json v = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", rawBytes}, {"target", kElementArrayBuffer}};
    for (uint32_t i : indices) {
      if (indexSize == 2) {
        const uint16_t s = static_cast<uint16_t>(i);
        bin_.append(reinterpret_cast<const char*>(&s), 2);
      } else {
        bin_.append(reinterpret_cast<const char*>(&i), 4);
      }
    }
    padTo4(bin_, '\0');
    return push(std::move(v));
  }

  const std::string& bin() const { return bin_; }
  size_t fallbackBytes() const { return fallbackBytes_; }
  json takeViews() { return std::move(views_); }

 private:
  int push(json v) {
    views_.push_back(std::move(v));
    return static_cast<int>(views_.size()) - 1;
  }

  [[maybe_unused]] int addCompressed(const std::vector<uint8_t>& enc, size_t rawBytes, size_t count, size_t stride,
                                     const char* mode, int target) {
    json ext = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", enc.size()}, {"byteStride", stride},
                {"count", count}, {"mode", mode}};
    bin_.append(reinterpret_cast<const char*>(enc.data()), enc.size());
    padTo4(bin_, '\0');
    json v = {{"buffer", 1}, {"byteOffset", fallbackBytes_}, {"byteLength", rawBytes}, {"target", target},
              {"extensions", {{kMeshopt, std::move(ext)}}}};
    if (target == kArrayBuffer) v["byteStride"] = stride;  // index views must not have one
    fallbackBytes_ += (rawBytes + 3) / 4 * 4;
    return push(std::move(v));
  }

  bool meshopt_;
  std::string bin_;
  size_t fallbackBytes_ = 0;
  json views_ = json::array();
};

template <typename T>
void put(std::vector<uint8_t>& out, size_t offset, T v) {
  std::memcpy(out.data() + offset, &v, sizeof v);
}

json floatArray(const float* v, int n) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(static_cast<double>(v[i]));
  return a;
}

// The tile's vertices in glTF's y-up frame (x, z, -y), as doubles, with
// their bounding box.
struct YUpPositions {
  std::vector<std::array<double, 3>> p;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  double centre[3] = {0, 0, 0};  // of the box: the node's translation
};

YUpPositions yUpPositions(const TileMesh& mesh) {
  YUpPositions out;
  const size_t n = mesh.positions.size();
  out.p.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3& v = mesh.positions[i];
    out.p[i] = {v.x, v.z, 0.0 - v.y};
    for (int a = 0; a < 3; ++a) {
      out.lo[a] = i == 0 ? out.p[i][a] : std::min(out.lo[a], out.p[i][a]);
      out.hi[a] = i == 0 ? out.p[i][a] : std::max(out.hi[a], out.p[i][a]);
    }
  }
  for (int a = 0; a < 3; ++a) out.centre[a] = (out.lo[a] + out.hi[a]) * 0.5;
  return out;
}

// POSITION as normalized int16 in the node's [-scale, scale] cube around
// the centre (KHR_mesh_quantization); sets the node's scale.
json quantizedPositionAccessor(BinaryBuilder& builder, const YUpPositions& y, json* node) {
  const size_t n = y.p.size();
  const double scale = std::max({y.hi[0] - y.lo[0], y.hi[1] - y.lo[1], y.hi[2] - y.lo[2], 1e-3}) * 0.5;
  (*node)["scale"] = {scale, scale, scale};
  const size_t stride = 8;  // int16 x 3 + 2 bytes padding: attributes are 4-byte aligned
  std::vector<uint8_t> data(n * stride, 0);
  int16_t qmin[3] = {32767, 32767, 32767}, qmax[3] = {-32767, -32767, -32767};
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const double t = std::clamp((y.p[i][a] - y.centre[a]) / scale, -1.0, 1.0);
      const auto q = static_cast<int16_t>(std::lround(t * 32767.0));
      put(data, i * stride + 2 * a, q);
      qmin[a] = std::min(qmin[a], q);
      qmax[a] = std::max(qmax[a], q);
    }
  }
  // Normalized accessors state min/max in their integer values.
  json acc = {{"count", n}, {"type", "VEC3"}, {"componentType", kShort}, {"normalized", true}};
  acc["min"] = {qmin[0], qmin[1], qmin[2]};
  acc["max"] = {qmax[0], qmax[1], qmax[2]};
  acc["bufferView"] = builder.addVertices(data, n, stride);
  return acc;
}

// POSITION as float32 relative to the centre.
json floatPositionAccessor(BinaryBuilder& builder, const YUpPositions& y) {
  const size_t n = y.p.size();
  const size_t stride = 12;
  std::vector<uint8_t> data(n * stride, 0);
  float fmin[3], fmax[3];
  for (int a = 0; a < 3; ++a) fmin[a] = std::numeric_limits<float>::max(), fmax[a] = -fmin[a];
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const float f = static_cast<float>(y.p[i][a] - y.centre[a]);
      put(data, i * stride + 4 * a, f);
      fmin[a] = std::min(fmin[a], f);
      fmax[a] = std::max(fmax[a], f);
    }
  }
  json acc = {{"count", n}, {"type", "VEC3"}, {"componentType", kFloat}};
  acc["min"] = floatArray(fmin, 3);
  acc["max"] = floatArray(fmax, 3);
  acc["bufferView"] = builder.addVertices(data, n, stride);
  return acc;
}

// TEXCOORD_0 = (u, 1 - v): as normalized uint16 when quantized, else float32.
json texcoordAccessor(BinaryBuilder& builder, const std::vector<Uv>& uv, bool quantize) {
  const size_t n = uv.size();
  std::vector<uint8_t> data;
  json acc = {{"count", n}, {"type", "VEC2"}};
  if (quantize) {
    data.assign(n * 4, 0);
    for (size_t i = 0; i < n; ++i) {
      const double t[2] = {uv[i].u, 1.0 - static_cast<double>(uv[i].v)};
      for (int a = 0; a < 2; ++a)
        put(data, i * 4 + 2 * a, static_cast<uint16_t>(std::lround(std::clamp(t[a], 0.0, 1.0) * 65535.0)));
    }
    acc["componentType"] = kUnsignedShort;
    acc["normalized"] = true;
    acc["bufferView"] = builder.addVertices(data, n, 4);
  } else {
    data.assign(n * 8, 0);
    for (size_t i = 0; i < n; ++i) {
      put(data, i * 8, uv[i].u);
      put(data, i * 8 + 4, static_cast<float>(1.0 - static_cast<double>(uv[i].v)));
    }
    acc["componentType"] = kFloat;
    acc["bufferView"] = builder.addVertices(data, n, 8);
  }
  return acc;
}

// The triangles' indices: uint16 when every index fits below 65535 (the
// restart value is not allowed), else uint32.
json indexAccessor(BinaryBuilder& builder, const TileMesh& mesh) {
  const size_t n = mesh.positions.size();
  const size_t indexSize = n <= 65535 ? 2 : 4;
  std::vector<uint32_t> indices;
  indices.reserve(mesh.triangles.size() * 3);
  uint32_t imin = std::numeric_limits<uint32_t>::max(), imax = 0;
  for (const Tri& t : mesh.triangles) {
    for (uint32_t v : t.v) {
      indices.push_back(v);
      imin = std::min(imin, v);
      imax = std::max(imax, v);
    }
  }
  return {{"bufferView", builder.addIndices(indices, n, indexSize)},
          {"componentType", indexSize == 2 ? kUnsignedShort : kUnsignedInt},
          {"count", indices.size()},
          {"type", "SCALAR"},
          {"min", {imin}},
          {"max", {imax}}};
}

// The mesh, its accessors and its material into `doc` (the node gets its
// translation, scale and mesh). The binary views are added in a fixed
// order: positions, texture coordinates, indices, image.
void addGeometry(json& doc, json& node, BinaryBuilder& builder, const TileMesh& mesh, const std::vector<Uv>& uv,
                 const std::vector<uint8_t>* jpeg, bool textured, const TileText& tile, const GlbOptions& options) {
  const YUpPositions y = yUpPositions(mesh);
  node["translation"] = {y.centre[0], y.centre[1], y.centre[2]};
  node["mesh"] = 0;
  json attributes, accessors = json::array();
  attributes["POSITION"] = accessors.size();
  accessors.push_back(options.quantize ? quantizedPositionAccessor(builder, y, &node)
                                       : floatPositionAccessor(builder, y));
  if (textured) {
    attributes["TEXCOORD_0"] = accessors.size();
    accessors.push_back(texcoordAccessor(builder, uv, options.quantize));
  }
  json prim = {{"attributes", std::move(attributes)}, {"indices", accessors.size()}, {"material", 0}, {"mode", 4}};
  accessors.push_back(indexAccessor(builder, mesh));
  doc["meshes"] = json::array({{{"name", tile.name}, {"primitives", json::array({std::move(prim)})}}});
  doc["accessors"] = std::move(accessors);

  json pbr = {{"metallicFactor", 0.0}, {"roughnessFactor", 1.0}};
  if (textured) {
    const int view = builder.addRaw(jpeg->data(), jpeg->size());
    doc["images"] = json::array({{{"bufferView", view}, {"mimeType", "image/jpeg"}, {"name", tile.textureFile}}});
    doc["samplers"] = json::array({{{"magFilter", kLinear},
                                    {"minFilter", kLinearMipmapLinear},
                                    {"wrapS", kClampToEdge},
                                    {"wrapT", kClampToEdge}}});
    doc["textures"] = json::array({{{"sampler", 0}, {"source", 0}}});
    pbr["baseColorTexture"] = {{"index", 0}, {"texCoord", 0}};
  } else {
    pbr["baseColorFactor"] = {0.8, 0.8, 0.8, 1.0};
  }
  doc["materials"] = json::array({{{"name", tile.name}, {"pbrMetallicRoughness", std::move(pbr)}}});
}

// buffers and bufferViews (with meshopt, the empty fallback buffer 1), and
// the extensions the tile uses, all of them required: quantized types are
// invalid without KHR_mesh_quantization, the fallback buffer holds no data
// without EXT_meshopt_compression.
void addBuffersAndExtensions(json& doc, BinaryBuilder& builder, bool hasGeometry, bool quantize, bool meshopt) {
  const std::string& bin = builder.bin();
  if (!bin.empty()) {
    json buffers = json::array({{{"byteLength", bin.size()}}});
    if (meshopt && builder.fallbackBytes() > 0) {
      buffers.push_back({{"byteLength", builder.fallbackBytes()}, {"extensions", {{kMeshopt, {{"fallback", true}}}}}});
    }
    doc["buffers"] = std::move(buffers);
    doc["bufferViews"] = builder.takeViews();
  }
  json used = json::array();
  if (hasGeometry && quantize) used.push_back(kQuantization);
  if (hasGeometry && meshopt) used.push_back(kMeshopt);
  if (!used.empty()) {
    doc["extensionsUsed"] = used;
    doc["extensionsRequired"] = used;
  }
}

// The GLB container: 12-byte header, the JSON chunk padded with spaces, the
// BIN chunk (when not empty) padded with zeros.
std::string glbContainer(const json& doc, const std::string& bin) {
  std::string jsonChunk = doc.dump();
  padTo4(jsonChunk, ' ');
  const size_t total = 12 + 8 + jsonChunk.size() + (bin.empty() ? 0 : 8 + bin.size());
  std::string out;
  out.reserve(total);
  appendU32(out, kGlbMagic);
  appendU32(out, 2);
  appendU32(out, static_cast<uint32_t>(total));
  appendU32(out, static_cast<uint32_t>(jsonChunk.size()));
  appendU32(out, kChunkJson);
  out += jsonChunk;
  if (!bin.empty()) {
    appendU32(out, static_cast<uint32_t>(bin.size()));
    appendU32(out, kChunkBin);
    out += bin;
  }
  return out;
}

}  // namespace

double glbPositionError(const Vec3& lo, const Vec3& hi, const GlbOptions& options) {
  const double half = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 0.0}) / 2;
  // Quantized: half a step of the int16 grid over [-scale, scale] (scale at
  // least 1 mm, as formatGlb makes it); float32: one unit in the last place
  // of the largest offset from the centre (rounding gives half of it).
  return options.quantize ? std::max(half, 1e-3) / 32767.0 : half * 0x1p-23;
}

bool glbMeshoptAvailable() {
#if LANDMESH_HAVE_MESHOPTIMIZER
  return true;
#else
  return false;
#endif
}

std::string formatGlb(const TileMesh& mesh, const std::vector<Uv>& uv, const std::vector<uint8_t>* jpeg,
                      const TileText& tile, const GlbOptions& options) {
  const bool meshopt = options.meshopt && glbMeshoptAvailable();
  const size_t n = mesh.positions.size();
  const bool hasGeometry = !mesh.triangles.empty() && n > 0;
  const bool textured = hasGeometry && jpeg && !jpeg->empty() && uv.size() == n;

  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "landmesh " LANDMESH_VERSION}};
  if (tile.tileFrame) {
    doc["asset"]["extras"] = {
        {"tile", tile.name},
        {"frame", "y up: x = east, y = up, z = -north in the 3D Tiles tile's east-north-up frame (its transform in "
                  "tileset.json); metres; node translation = tile centre"}};
  } else {
    doc["asset"]["extras"] = {
        {"tile", tile.name},
        {"origin", {tile.origin[0], tile.origin[1], tile.origin[2]}},
        {"frame", "y up: x = E - x0, y = height, z = -(N - y0); metres; node translation = tile centre"}};
  }
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"nodes", {0}}}});
  json node = {{"name", tile.name}};
  BinaryBuilder builder(meshopt);
  if (hasGeometry) addGeometry(doc, node, builder, mesh, uv, jpeg, textured, tile, options);
  doc["nodes"] = json::array({std::move(node)});
  addBuffersAndExtensions(doc, builder, hasGeometry, options.quantize, meshopt);
  return glbContainer(doc, builder.bin());
}

}  // namespace landmesh
