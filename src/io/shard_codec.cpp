#include "landmesh/io/shard_codec.hpp"

#include <zstd.h>

#include <cstring>
#include <type_traits>

#include "landmesh/io/atomic_file.hpp"

namespace landmesh {
namespace {

constexpr uint32_t kSeamMagic = 0x534D4C31;   // "1LMS"
constexpr uint32_t kPieceMagic = 0x504D4C31;  // "1LMP"
constexpr uint32_t kFormat = 1;

// A raw image written field by field (no struct padding reaches the file).
class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof v);
  }
  template <class T>
  void putArray(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  bool get(T* v) {
    if (bytes_.size() - at_ < sizeof(T)) return false;
    std::memcpy(v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  template <class T>
  bool getArray(std::vector<T>* v) {
    uint64_t n = 0;
    if (!get(&n) || n > (bytes_.size() - at_) / sizeof(T)) return false;
    v->resize(n);
    // An empty vector's data() may be null, which memcpy must not be given.
    if (n != 0) std::memcpy(v->data(), bytes_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return true;
  }
  bool atEnd() const { return at_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t at_ = 0;
};

// magic, format, checksum of the raw image, then the zstd frame of it.
Status seal(uint32_t magic, const std::string& raw, std::string* out) {
  std::string frame(ZSTD_compressBound(raw.size()), '\0');
  const std::size_t n = ZSTD_compress(frame.data(), frame.size(), raw.data(), raw.size(), 3);
  if (ZSTD_isError(n)) return Status::runtime(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  frame.resize(n);
  Writer w;
  w.put(magic);
  w.put(kFormat);
  w.put<uint64_t>(checksum64(raw));
  *out = w.bytes() + frame;
  return Status::ok();
}

Status unseal(std::string_view bytes, uint32_t magic, const char* what, std::string* raw) {
  Reader r(bytes);
  uint32_t m = 0, format = 0;
  uint64_t sum = 0;
  if (!r.get(&m) || m != magic) return Status::runtime(std::string("not a landmesh ") + what + " image");
  if (!r.get(&format) || format != kFormat || !r.get(&sum))
    return Status::runtime(std::string("landmesh ") + what + " image of another format");
  const std::string_view frame = bytes.substr(16);
  const unsigned long long size = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > (uint64_t{1} << 34))
    return Status::runtime(std::string("landmesh ") + what + " image is corrupt");
  raw->resize(size);
  const std::size_t n = ZSTD_decompress(raw->data(), raw->size(), frame.data(), frame.size());
  if (ZSTD_isError(n) || n != size || checksum64(*raw) != sum)
    return Status::runtime(std::string("landmesh ") + what + " image is corrupt");
  return Status::ok();
}

void putKey(Writer& w, TileKey k) {
  w.put(k.row);
  w.put(k.col);
}
bool getKey(Reader& r, TileKey* k) { return r.get(&k->row) && r.get(&k->col); }

}  // namespace

Status packSeamSides(TileKey key, const SeamSides& sides, std::string* out) {
  Writer w;
  putKey(w, key);
  for (const auto& side : sides) {
    w.put<uint64_t>(side.size());
    for (const SeamPoint& p : side) {
      w.put(p.position);
      w.put(p.slideMin);
      w.put(p.slideMax);
      w.put<uint8_t>(p.connectedToNext ? 1 : 0);
    }
  }
  return seal(kSeamMagic, w.bytes(), out);
}

Status unpackSeamSides(std::string_view bytes, TileKey* key, SeamSides* sides) {
  std::string raw;
  LANDMESH_RETURN_IF_ERROR(unseal(bytes, kSeamMagic, "seam", &raw));
  Reader r(raw);
  bool ok = getKey(r, key);
  for (auto& side : *sides) {
    uint64_t n = 0;
    ok = ok && r.get(&n) && n <= raw.size();
    side.assign(ok ? n : 0, SeamPoint{});
    for (SeamPoint& p : side) {
      uint8_t connected = 0;
      ok = ok && r.get(&p.position) && r.get(&p.slideMin) && r.get(&p.slideMax) && r.get(&connected) && connected <= 1;
      p.connectedToNext = connected == 1;
    }
  }
  if (!ok || !r.atEnd()) return Status::runtime("landmesh seam image is corrupt");
  return Status::ok();
}

Status packLodPiece(const LodPiece& piece, std::string* out) {
  Writer w;
  putKey(w, piece.key);
  w.putArray(piece.mesh.positions);
  w.putArray(piece.mesh.colors);
  w.putArray(piece.mesh.triangles);
  w.put(piece.core);
  w.put(piece.px0);
  w.put(piece.py0);
  w.put(piece.pw);
  w.put(piece.ph);
  w.putArray(piece.z);
  w.putArray(piece.xs);
  w.putArray(piece.ys);
  w.putArray(piece.rgb);
  w.put(piece.tw);
  w.put(piece.th);
  return seal(kPieceMagic, w.bytes(), out);
}

Status unpackLodPiece(std::string_view bytes, LodPiece* piece) {
  std::string raw;
  LANDMESH_RETURN_IF_ERROR(unseal(bytes, kPieceMagic, "3D Tiles piece", &raw));
  Reader r(raw);
  LodPiece p;
  const bool ok = getKey(r, &p.key) && r.getArray(&p.mesh.positions) && r.getArray(&p.mesh.colors) &&
                  r.getArray(&p.mesh.triangles) && r.get(&p.core) && r.get(&p.px0) && r.get(&p.py0) &&
                  r.get(&p.pw) && r.get(&p.ph) && r.getArray(&p.z) && r.getArray(&p.xs) && r.getArray(&p.ys) &&
                  r.getArray(&p.rgb) && r.get(&p.tw) && r.get(&p.th) && r.atEnd();
  if (!ok) return Status::runtime("landmesh 3D Tiles piece image is corrupt");
  *piece = std::move(p);
  return Status::ok();
}

}  // namespace landmesh
