#include "landmesh/io/mesh_codec.hpp"

#include <zstd.h>

#include <cstring>

namespace landmesh {
namespace {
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
  out->resize(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(out->data(), out->size(), raw.data(), raw.size(), level);
  if (ZSTD_isError(n)) return Status::runtime(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out->resize(n);
  out->shrink_to_fit();
  return Status::ok();
}

Status unpackMesh(const std::vector<uint8_t>& bytes, TileMesh* mesh) {
  const unsigned long long size = ZSTD_getFrameContentSize(bytes.data(), bytes.size());
  if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size < sizeof(Header))
    return Status::runtime("not a packed landmesh mesh");
  std::vector<uint8_t> raw(size);
  const std::size_t n = ZSTD_decompress(raw.data(), raw.size(), bytes.data(), bytes.size());
  if (ZSTD_isError(n)) return Status::runtime(std::string("zstd decompression failed: ") + ZSTD_getErrorName(n));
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

}  // namespace landmesh
