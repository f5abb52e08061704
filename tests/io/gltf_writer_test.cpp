// glb writer: the bytes are parsed back (header, chunks, JSON, accessors,
// meshopt streams decoded with meshoptimizer) and compared with the mesh.
#include "landmesh/io/gltf_writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#if LANDMESH_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif

namespace landmesh {
namespace {

using nlohmann::json;

struct Glb {
  uint32_t magic = 0, version = 0, length = 0;
  json doc;
  std::string jsonChunk, bin;
};

uint32_t u32(const std::string& s, size_t at) {
  uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

Glb parseGlb(const std::string& bytes) {
  Glb g;
  EXPECT_GE(bytes.size(), 20u);
  g.magic = u32(bytes, 0);
  g.version = u32(bytes, 4);
  g.length = u32(bytes, 8);
  const uint32_t jsonLength = u32(bytes, 12);
  EXPECT_EQ(u32(bytes, 16), 0x4E4F534Au);
  EXPECT_EQ(jsonLength % 4, 0u);
  g.jsonChunk = bytes.substr(20, jsonLength);
  g.doc = json::parse(g.jsonChunk);
  size_t at = 20 + jsonLength;
  if (at < bytes.size()) {
    const uint32_t binLength = u32(bytes, at);
    EXPECT_EQ(u32(bytes, at + 4), 0x004E4942u);
    EXPECT_EQ(binLength % 4, 0u);
    g.bin = bytes.substr(at + 8, binLength);
    at += 8 + binLength;
  }
  EXPECT_EQ(at, bytes.size());
  return g;
}

// The bytes of a bufferView, decoded when it is meshopt-compressed.
std::string viewBytes(const Glb& g, int viewIndex) {
  const json& v = g.doc["bufferViews"][viewIndex];
  if (v.contains("extensions") && v["extensions"].contains("EXT_meshopt_compression")) {
#if LANDMESH_HAVE_MESHOPTIMIZER
    const json& e = v["extensions"]["EXT_meshopt_compression"];
    EXPECT_EQ(e["buffer"], 0);
    const size_t count = e["count"], stride = e["byteStride"];
    const std::string enc = g.bin.substr(e["byteOffset"].get<size_t>(), e["byteLength"].get<size_t>());
    std::string out(count * stride, '\0');
    int rc;
    if (e["mode"] == "ATTRIBUTES") {
      rc = meshopt_decodeVertexBuffer(out.data(), count, stride, reinterpret_cast<const unsigned char*>(enc.data()),
                                      enc.size());
    } else {
      EXPECT_EQ(e["mode"], "TRIANGLES");
      rc = meshopt_decodeIndexBuffer(out.data(), count, stride, reinterpret_cast<const unsigned char*>(enc.data()),
                                     enc.size());
    }
    EXPECT_EQ(rc, 0) << "meshopt decode failed";
    EXPECT_EQ(out.size(), v["byteLength"].get<size_t>());
    return out;
#else
    ADD_FAILURE() << "meshopt view in a build without meshoptimizer";
    return {};
#endif
  }
  EXPECT_EQ(v["buffer"], 0);
  const size_t off = v["byteOffset"], len = v["byteLength"];
  EXPECT_LE(off + len, g.bin.size());
  return g.bin.substr(off, len);
}

// Accessor values as doubles (normalized integers mapped to [-1, 1] / [0, 1]),
// `components` per element; also returns the raw (unnormalized) values.
std::vector<double> readAccessor(const Glb& g, int index, std::vector<double>* raw = nullptr) {
  const json& a = g.doc["accessors"][index];
  const json& v = g.doc["bufferViews"][a["bufferView"].get<int>()];
  const std::string bytes = viewBytes(g, a["bufferView"]);
  const int type = a["componentType"];
  const bool normalized = a.value("normalized", false);
  const int comps = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC2" ? 2 : a["type"] == "VEC3" ? 3 : 4;
  const int size = type == 5126 || type == 5125 ? 4 : 2;
  const size_t stride = v.value("byteStride", static_cast<size_t>(comps * size));
  const size_t count = a["count"], offset = a.value("byteOffset", static_cast<size_t>(0));
  EXPECT_LE(offset + (count - 1) * stride + comps * size, bytes.size());
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    for (int c = 0; c < comps; ++c) {
      const char* p = bytes.data() + offset + i * stride + c * size;
      double r = 0, x = 0;
      if (type == 5126) {
        float f;
        std::memcpy(&f, p, 4);
        r = x = f;
      } else if (type == 5125) {
        uint32_t u;
        std::memcpy(&u, p, 4);
        r = x = u;
      } else if (type == 5123) {
        uint16_t u;
        std::memcpy(&u, p, 2);
        r = u;
        x = normalized ? u / 65535.0 : u;
      } else if (type == 5122) {
        int16_t s;
        std::memcpy(&s, p, 2);
        r = s;
        x = normalized ? std::max(s / 32767.0, -1.0) : s;
      } else {
        ADD_FAILURE() << "unexpected componentType " << type;
      }
      out.push_back(x);
      if (raw) raw->push_back(r);
    }
  }
  return out;
}

// A small tile far from the raster origin: 5 x 4 vertices, 2 m spacing,
// heights varying, triangles counter-clockwise seen from above.
TileMesh makeMesh(double x0 = 1000.0, double y0 = 2000.0, int nx = 5, int ny = 4) {
  TileMesh m;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      m.positions.push_back({x0 + 2.0 * i + 0.25, y0 + 2.0 * j + 0.75, 150.0 + 0.37 * i - 0.81 * j + (i * j % 3)});
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const uint32_t a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      m.triangles.push_back({{a, b, d}});
      m.triangles.push_back({{a, d, c}});
    }
  return m;
}

std::vector<Uv> makeUv(const TileMesh& m) {
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Vec3& p : m.positions)
    xmin = std::min(xmin, p.x), xmax = std::max(xmax, p.x), ymin = std::min(ymin, p.y), ymax = std::max(ymax, p.y);
  std::vector<Uv> uv;
  for (const Vec3& p : m.positions)
    uv.push_back({static_cast<float>((p.x - xmin) / (xmax - xmin)), static_cast<float>((p.y - ymin) / (ymax - ymin))});
  return uv;
}

std::vector<uint8_t> makeJpeg() {
  std::vector<uint8_t> rgb(16 * 8 * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 7);
  std::vector<uint8_t> jpeg;
  EXPECT_TRUE(encodeJpeg(rgb.data(), 16, 8, 90, &jpeg).isOk());
  return jpeg;
}

TileText makeText(bool textured) {
  TileText t;
  t.name = "2_3";
  t.textureFile = textured ? "2_3.jpg" : "";
  t.origin[0] = 870123.5;
  t.origin[1] = 6617000.25;
  return t;
}

const json& primitive(const Glb& g) { return g.doc["meshes"][0]["primitives"][0]; }

// World positions in glTF's frame: node translation + scale * accessor.
std::vector<std::array<double, 3>> worldPositions(const Glb& g) {
  const json& node = g.doc["nodes"][0];
  std::vector<double> v = readAccessor(g, primitive(g)["attributes"]["POSITION"]);
  double t[3], s[3] = {1, 1, 1};
  for (int a = 0; a < 3; ++a) t[a] = node["translation"][a];
  if (node.contains("scale"))
    for (int a = 0; a < 3; ++a) s[a] = node["scale"][a];
  std::vector<std::array<double, 3>> out;
  for (size_t i = 0; i + 2 < v.size(); i += 3) out.push_back({t[0] + s[0] * v[i], t[1] + s[1] * v[i + 1], t[2] + s[2] * v[i + 2]});
  return out;
}

void expectPositions(const Glb& g, const TileMesh& m, double tolerance) {
  auto w = worldPositions(g);
  ASSERT_EQ(w.size(), m.positions.size());
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(w[i][0], m.positions[i].x, tolerance) << i;
    EXPECT_NEAR(w[i][1], m.positions[i].z, tolerance) << i;   // y up = height
    EXPECT_NEAR(w[i][2], -m.positions[i].y, tolerance) << i;  // z = -(N - y0)
  }
}

std::vector<uint32_t> readIndices(const Glb& g) {
  std::vector<uint32_t> out;
  for (double d : readAccessor(g, primitive(g)["indices"])) out.push_back(static_cast<uint32_t>(d));
  return out;
}

std::vector<std::array<uint32_t, 3>> canonicalTriangles(const std::vector<uint32_t>& idx) {
  std::vector<std::array<uint32_t, 3>> out;
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    std::array<uint32_t, 3> tri = {idx[t], idx[t + 1], idx[t + 2]};
    std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
    out.push_back(tri);
  }
  return out;
}

TEST(GltfWriter, HeaderChunksAndPadding) {
  const TileMesh m = makeMesh();
  const auto jpeg = makeJpeg();
  const std::string bytes = formatGlb(m, makeUv(m), &jpeg, makeText(true), GlbOptions());
  const Glb g = parseGlb(bytes);
  EXPECT_EQ(g.magic, 0x46546C67u);
  EXPECT_EQ(g.version, 2u);
  EXPECT_EQ(g.length, bytes.size());
  // JSON padded with spaces (parse succeeded), BIN with zeros.
  EXPECT_EQ(g.jsonChunk.find('\0'), std::string::npos);
  EXPECT_EQ(g.doc["asset"]["version"], "2.0");
  EXPECT_EQ(g.doc["asset"]["generator"], "landmesh " LANDMESH_VERSION);
  EXPECT_EQ(g.doc["asset"]["extras"]["origin"], json({870123.5, 6617000.25, 0.0}));
  ASSERT_EQ(g.doc["buffers"].size(), 1u);
  EXPECT_LE(g.doc["buffers"][0]["byteLength"].get<size_t>(), g.bin.size());
  EXPECT_GT(g.doc["buffers"][0]["byteLength"].get<size_t>() + 4, g.bin.size());
  for (const json& v : g.doc["bufferViews"]) EXPECT_EQ(v["byteOffset"].get<size_t>() % 4, 0u);
  EXPECT_FALSE(g.doc.contains("extensionsUsed"));
}

TEST(GltfWriter, PositionsAreYUpRelativeToTheNodeTranslationWithExactMinMax) {
  const TileMesh m = makeMesh();
  const Glb g = parseGlb(formatGlb(m, {}, nullptr, makeText(false), GlbOptions()));
  const json& node = g.doc["nodes"][0];
  EXPECT_EQ(node["name"], "2_3");
  EXPECT_EQ(node["mesh"], 0);
  // Translation is the bounding-box centre in the y-up frame.
  EXPECT_DOUBLE_EQ(node["translation"][0].get<double>(), 1000.25 + 4.0);
  EXPECT_DOUBLE_EQ(node["translation"][2].get<double>(), -(2000.75 + 3.0));
  const json& acc = g.doc["accessors"][primitive(g)["attributes"]["POSITION"].get<int>()];
  EXPECT_EQ(acc["componentType"], 5126);
  EXPECT_EQ(acc["count"], m.positions.size());
  const std::vector<double> v = readAccessor(g, primitive(g)["attributes"]["POSITION"]);
  for (int a = 0; a < 3; ++a) {
    double lo = 1e300, hi = -1e300;
    for (size_t i = a; i < v.size(); i += 3) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    EXPECT_EQ(acc["min"][a].get<double>(), lo);  // exactly the float data
    EXPECT_EQ(acc["max"][a].get<double>(), hi);
    EXPECT_LT(std::abs(lo), 10.0);  // small local floats
    EXPECT_NEAR(lo, -hi, 1e-4);
  }
  expectPositions(g, m, 1e-5);
  const json& mat = g.doc["materials"][0]["pbrMetallicRoughness"];
  EXPECT_EQ(mat["metallicFactor"], 0.0);
  EXPECT_EQ(mat["roughnessFactor"], 1.0);
  EXPECT_EQ(mat["baseColorFactor"], json({0.8, 0.8, 0.8, 1.0}));
  EXPECT_FALSE(primitive(g)["attributes"].contains("TEXCOORD_0"));
  EXPECT_FALSE(g.doc.contains("images"));
}

TEST(GltfWriter, FarFromTheOriginKeepsSubMillimetrePrecision) {
  // 40 km from the raster origin: float32 of the absolute value would be off by ~2 mm.
  const TileMesh m = makeMesh(40000.123, 39000.456, 60, 60);
  const Glb g = parseGlb(formatGlb(m, {}, nullptr, makeText(false), GlbOptions()));
  expectPositions(g, m, 2e-5);
}

TEST(GltfWriter, TrianglesStayCounterClockwiseSeenFromAboveInTheYUpFrame) {
  const TileMesh m = makeMesh();
  const Glb g = parseGlb(formatGlb(m, {}, nullptr, makeText(false), GlbOptions()));
  const auto w = worldPositions(g);
  const auto idx = readIndices(g);
  ASSERT_EQ(idx.size(), m.triangles.size() * 3);
  for (size_t t = 0; t < idx.size(); t += 3) {
    const auto &a = w[idx[t]], &b = w[idx[t + 1]], &c = w[idx[t + 2]];
    // y component of (b - a) x (c - a): the front-face normal points up.
    const double ny = (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]);
    EXPECT_GT(ny, 0.0) << "triangle " << t / 3;
  }
}

TEST(GltfWriter, IndicesMatchTheMeshAndUseUint16WhenTheyFit) {
  const TileMesh m = makeMesh();
  const Glb g = parseGlb(formatGlb(m, {}, nullptr, makeText(false), GlbOptions()));
  const json& acc = g.doc["accessors"][primitive(g)["indices"].get<int>()];
  EXPECT_EQ(acc["componentType"], 5123);
  EXPECT_EQ(acc["count"], m.triangles.size() * 3);
  EXPECT_EQ(acc["min"][0], 0);
  EXPECT_EQ(acc["max"][0], m.positions.size() - 1);
  const auto idx = readIndices(g);
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(idx[t * 3 + k], m.triangles[t].v[k]);
  EXPECT_EQ(g.doc["bufferViews"][acc["bufferView"].get<int>()]["target"], 34963);
  EXPECT_EQ(primitive(g)["mode"], 4);

  const TileMesh big = makeMesh(0, 0, 300, 220);  // 66000 vertices
  const Glb gb = parseGlb(formatGlb(big, {}, nullptr, makeText(false), GlbOptions()));
  EXPECT_EQ(gb.doc["accessors"][primitive(gb)["indices"].get<int>()]["componentType"], 5125);
  const auto bidx = readIndices(gb);
  ASSERT_EQ(bidx.size(), big.triangles.size() * 3);
  EXPECT_EQ(bidx.back(), big.triangles.back().v[2]);
}

TEST(GltfWriter, EmbedsTheJpegAndFlipsV) {
  const TileMesh m = makeMesh();
  const auto uv = makeUv(m);
  const auto jpeg = makeJpeg();
  const Glb g = parseGlb(formatGlb(m, uv, &jpeg, makeText(true), GlbOptions()));
  ASSERT_EQ(g.doc["images"].size(), 1u);
  const json& image = g.doc["images"][0];
  EXPECT_EQ(image["mimeType"], "image/jpeg");
  const std::string img = viewBytes(g, image["bufferView"]);
  EXPECT_EQ(img, std::string(jpeg.begin(), jpeg.end()));
  EXPECT_EQ(g.doc["textures"][0]["source"], 0);
  const json& sampler = g.doc["samplers"][g.doc["textures"][0]["sampler"].get<int>()];
  EXPECT_EQ(sampler["wrapS"], 33071);
  EXPECT_EQ(sampler["wrapT"], 33071);
  EXPECT_EQ(g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"], 0);
  EXPECT_EQ(primitive(g)["material"], 0);
  const std::vector<double> t = readAccessor(g, primitive(g)["attributes"]["TEXCOORD_0"]);
  ASSERT_EQ(t.size(), uv.size() * 2);
  for (size_t i = 0; i < uv.size(); ++i) {
    EXPECT_EQ(t[2 * i], uv[i].u);
    EXPECT_NEAR(t[2 * i + 1], 1.0 - uv[i].v, 1e-7);
  }
  // The south-west vertex (v = 0, bottom of the image) is at glTF v = 1.
  EXPECT_EQ(t[1], 1.0);
}

TEST(GltfWriter, IsDeterministic) {
  const TileMesh m = makeMesh();
  const auto uv = makeUv(m);
  const auto jpeg = makeJpeg();
  for (bool q : {false, true}) {
    GlbOptions o;
    o.quantize = q;
    o.meshopt = q;
    EXPECT_EQ(formatGlb(m, uv, &jpeg, makeText(true), o), formatGlb(m, uv, &jpeg, makeText(true), o));
  }
}

TEST(GltfWriter, EmptyMeshGivesAValidGlbWithAnEmptyNode) {
  const auto jpeg = makeJpeg();
  const std::string bytes = formatGlb(TileMesh(), {}, &jpeg, makeText(true), GlbOptions());
  const Glb g = parseGlb(bytes);
  EXPECT_EQ(g.length, bytes.size());
  EXPECT_TRUE(g.bin.empty());
  EXPECT_FALSE(g.doc["nodes"][0].contains("mesh"));
  EXPECT_FALSE(g.doc.contains("buffers"));
  EXPECT_FALSE(g.doc.contains("accessors"));
}

TEST(GltfWriter, QuantizedPositionsAndUvsWithinQuantizationError) {
  const TileMesh m = makeMesh();
  const auto uv = makeUv(m);
  const auto jpeg = makeJpeg();
  GlbOptions o;
  o.quantize = true;
  const Glb g = parseGlb(formatGlb(m, uv, &jpeg, makeText(true), o));
  EXPECT_EQ(g.doc["extensionsUsed"], json({"KHR_mesh_quantization"}));
  EXPECT_EQ(g.doc["extensionsRequired"], json({"KHR_mesh_quantization"}));
  const json& node = g.doc["nodes"][0];
  const double scale = node["scale"][0];
  EXPECT_DOUBLE_EQ(scale, 4.0);  // half of the 8 m east-west extent
  const int posIndex = primitive(g)["attributes"]["POSITION"];
  const json& acc = g.doc["accessors"][posIndex];
  EXPECT_EQ(acc["componentType"], 5122);
  EXPECT_TRUE(acc["normalized"].get<bool>());
  EXPECT_EQ(g.doc["bufferViews"][acc["bufferView"].get<int>()]["byteStride"], 8);
  std::vector<double> raw;
  readAccessor(g, posIndex, &raw);
  for (int a = 0; a < 3; ++a) {
    double lo = 1e9, hi = -1e9;
    for (size_t i = a; i < raw.size(); i += 3) lo = std::min(lo, raw[i]), hi = std::max(hi, raw[i]);
    EXPECT_EQ(acc["min"][a].get<double>(), lo);
    EXPECT_EQ(acc["max"][a].get<double>(), hi);
  }
  expectPositions(g, m, scale / 32767.0 * 0.5 + 1e-9);
  const std::vector<double> t = readAccessor(g, primitive(g)["attributes"]["TEXCOORD_0"]);
  for (size_t i = 0; i < uv.size(); ++i) {
    EXPECT_NEAR(t[2 * i], uv[i].u, 0.5 / 65535 + 1e-9);
    EXPECT_NEAR(t[2 * i + 1], 1.0 - uv[i].v, 0.5 / 65535 + 1e-7);
  }
}

// glbPositionError bounds what a reader gets back, float or quantized, on a
// tile of 3D Tiles' size (a root of 100 km); tileset.json grows its boxes by it.
TEST(GltfWriter, PositionErrorBoundsTheDecodedPositions) {
  for (const double spacing : {2.0, 800.0}) {
    TileMesh m = makeMesh(-30.0 * spacing, -20.0 * spacing, 61, 41);
    for (Vec3& p : m.positions) p.x *= spacing / 2, p.y *= spacing / 2;
    Vec3 lo = m.positions[0], hi = lo;
    for (const Vec3& p : m.positions) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    for (const bool quantize : {false, true}) {
      SCOPED_TRACE(testing::Message() << "spacing " << spacing << " quantize " << quantize);
      GlbOptions o;
      o.quantize = quantize;
      const double bound = glbPositionError(lo, hi, o);
      const Glb g = parseGlb(formatGlb(m, {}, nullptr, makeText(false), o));
      const auto w = worldPositions(g);
      double worst = 0;
      for (size_t i = 0; i < w.size(); ++i) {
        worst = std::max({worst, std::abs(w[i][0] - m.positions[i].x), std::abs(w[i][1] - m.positions[i].z),
                          std::abs(w[i][2] + m.positions[i].y)});
      }
      EXPECT_LE(worst, bound);
      if (quantize) EXPECT_GT(worst, bound / 10);  // a bound, not a wild guess
    }
  }
}

// A tile of a tileset says its glb is in the tile's frame, not the raster's.
TEST(GltfWriter, TileFrameIsNamedInTheExtras) {
  TileText t = makeText(false);
  t.tileFrame = true;
  const Glb g = parseGlb(formatGlb(makeMesh(), {}, nullptr, t, GlbOptions()));
  EXPECT_FALSE(g.doc["asset"]["extras"].contains("origin"));
  EXPECT_NE(g.doc["asset"]["extras"]["frame"].get<std::string>().find("east-north-up"), std::string::npos);
  const Glb raster = parseGlb(formatGlb(makeMesh(), {}, nullptr, makeText(false), GlbOptions()));
  EXPECT_NE(raster.doc["asset"]["extras"]["frame"].get<std::string>().find("x = E - x0"), std::string::npos);
}

#if LANDMESH_HAVE_MESHOPTIMIZER
TEST(GltfWriter, MeshoptStreamsDecodeToThePlainData) {
  const TileMesh m = makeMesh(500, 700, 40, 30);
  const auto uv = makeUv(m);
  const auto jpeg = makeJpeg();
  ASSERT_TRUE(glbMeshoptAvailable());
  for (bool q : {false, true}) {
    GlbOptions plain, packed;
    plain.quantize = packed.quantize = q;
    packed.meshopt = true;
    const std::string plainBytes = formatGlb(m, uv, &jpeg, makeText(true), plain);
    const std::string packedBytes = formatGlb(m, uv, &jpeg, makeText(true), packed);
    EXPECT_LT(packedBytes.size(), plainBytes.size());
    const Glb a = parseGlb(plainBytes), b = parseGlb(packedBytes);
    const json& used = b.doc["extensionsRequired"];
    EXPECT_NE(std::find(used.begin(), used.end(), "EXT_meshopt_compression"), used.end());
    EXPECT_EQ(b.doc["extensionsUsed"], used);
    ASSERT_EQ(b.doc["buffers"].size(), 2u);
    EXPECT_TRUE(b.doc["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"].get<bool>());
    EXPECT_FALSE(b.doc["buffers"][1].contains("uri"));
    for (const char* attr : {"POSITION", "TEXCOORD_0"}) {
      EXPECT_EQ(readAccessor(a, primitive(a)["attributes"][attr]), readAccessor(b, primitive(b)["attributes"][attr]))
          << attr << " quantize=" << q;
    }
    // The index codec may rotate a triangle's corners (winding kept): compare rotated to the smallest first.
    EXPECT_EQ(canonicalTriangles(readIndices(a)), canonicalTriangles(readIndices(b)));
    EXPECT_EQ(viewBytes(b, b.doc["images"][0]["bufferView"]), std::string(jpeg.begin(), jpeg.end()));
    expectPositions(b, m, q ? 1e-3 : 1e-5);
  }
}
#endif

}  // namespace
}  // namespace landmesh
