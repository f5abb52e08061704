#include "landmesh/io/mesh_codec.hpp"

#include <zstd.h>

#include <cstring>

namespace landmesh {
namespace {

// zstd around a raw image (`what` names the data in messages).
Status compress(const std::vector<uint8_t>& raw, int level, std::vector<uint8_t>* out) {
  out->resize(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(out->data(), out->size(), raw.data(), raw.size(), level);
  if (ZSTD_isError(n)) return Status::runtime(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out->resize(n);
  out->shrink_to_fit();
  return Status::ok();
}

Status decompress(const std::vector<uint8_t>& bytes, std::size_t minSize, const char* what, std::vector<uint8_t>* raw) {
  const unsigned long long size = ZSTD_getFrameContentSize(bytes.data(), bytes.size());
  if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size < minSize)
    return Status::runtime(std::string("not a packed landmesh ") + what);
  raw->resize(size);
  const std::size_t n = ZSTD_decompress(raw->data(), raw->size(), bytes.data(), bytes.size());
  if (ZSTD_isError(n)) return Status::runtime(std::string("zstd decompression failed: ") + ZSTD_getErrorName(n));
  raw->resize(n);
  return Status::ok();
}

constexpr uint32_t kMagic = 0x4D4C4D31;  // "1MLM"
struct Header {
  uint32_t magic;
  uint32_t reserved;
  uint64_t vertices;
  uint64_t triangles;
};
}  // namespace

Status packMesh(const TileMesh& mesh, std::vector<uint8_t>* out, int level) {
  const Header h{kMagic, 0, mesh.positions.size(), mesh.triangles.size()};
  const std::size_t pBytes = mesh.positions.size() * sizeof(Vec3), tBytes = mesh.triangles.size() * sizeof(Tri);
  std::vector<uint8_t> raw(sizeof h + pBytes + tBytes);
  std::memcpy(raw.data(), &h, sizeof h);
  if (pBytes) std::memcpy(raw.data() + sizeof h, mesh.positions.data(), pBytes);
  if (tBytes) std::memcpy(raw.data() + sizeof h + pBytes, mesh.triangles.data(), tBytes);
  return compress(raw, level, out);
}

Status unpackMesh(const std::vector<uint8_t>& bytes, TileMesh* mesh) {
  std::vector<uint8_t> raw;
  LANDMESH_RETURN_IF_ERROR(decompress(bytes, sizeof(Header), "mesh", &raw));
  const std::size_t n = raw.size();
  Header h;
  std::memcpy(&h, raw.data(), sizeof h);
  if (h.magic != kMagic || sizeof h + h.vertices * sizeof(Vec3) + h.triangles * sizeof(Tri) != n)
    return Status::runtime("packed mesh is corrupt");
  mesh->positions.resize(h.vertices);
  mesh->triangles.resize(h.triangles);
  mesh->colors.clear();
  if (h.vertices) std::memcpy(mesh->positions.data(), raw.data() + sizeof h, h.vertices * sizeof(Vec3));
  if (h.triangles)
    std::memcpy(mesh->triangles.data(), raw.data() + sizeof h + h.vertices * sizeof(Vec3), h.triangles * sizeof(Tri));
  return Status::ok();
}

namespace {
constexpr uint32_t kGridMagic = 0x4D4C4731;  // "1GLM"
struct GridHeader {
  uint32_t magic;
  int32_t width;
  int32_t height;
  uint32_t reserved;
};
}  // namespace

Status packGrid(const HeightGrid& g, std::vector<uint8_t>* out, int level) {
  const std::size_t n = g.z.size();
  const GridHeader h{kGridMagic, g.width, g.height, 0};
  std::vector<uint8_t> raw(sizeof h + (g.xs.size() + g.ys.size()) * sizeof(double) + n * sizeof(float));
  uint8_t* p = raw.data();
  std::memcpy(p, &h, sizeof h);
  p += sizeof h;
  std::memcpy(p, g.xs.data(), g.xs.size() * sizeof(double));
  p += g.xs.size() * sizeof(double);
  std::memcpy(p, g.ys.data(), g.ys.size() * sizeof(double));
  p += g.ys.size() * sizeof(double);
  const auto* bytes = reinterpret_cast<const uint8_t*>(g.z.data());
  for (int b = 0; b < 4; ++b)
    for (std::size_t k = 0; k < n; ++k) *p++ = bytes[k * 4 + b];
  return compress(raw, level, out);
}

Status unpackGrid(const std::vector<uint8_t>& bytes, HeightGrid* g) {
  std::vector<uint8_t> raw;
  LANDMESH_RETURN_IF_ERROR(decompress(bytes, sizeof(GridHeader), "grid", &raw));
  const std::size_t m = raw.size();
  GridHeader h;
  std::memcpy(&h, raw.data(), sizeof h);
  const std::size_t n = static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.height);
  if (h.magic != kGridMagic || h.width < 0 || h.height < 0 ||
      sizeof h + (static_cast<std::size_t>(h.width) + h.height) * sizeof(double) + n * sizeof(float) != m)
    return Status::runtime("packed grid is corrupt");
  const uint8_t* p = raw.data() + sizeof h;
  g->width = h.width;
  g->height = h.height;
  g->xs.resize(static_cast<std::size_t>(h.width));
  g->ys.resize(static_cast<std::size_t>(h.height));
  g->z.resize(n);
  g->colors.clear();
  std::memcpy(g->xs.data(), p, g->xs.size() * sizeof(double));
  p += g->xs.size() * sizeof(double);
  std::memcpy(g->ys.data(), p, g->ys.size() * sizeof(double));
  p += g->ys.size() * sizeof(double);
  auto* zb = reinterpret_cast<uint8_t*>(g->z.data());
  for (int b = 0; b < 4; ++b)
    for (std::size_t k = 0; k < n; ++k) zb[k * 4 + b] = *p++;
  return Status::ok();
}

}  // namespace landmesh
