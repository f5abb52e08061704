#include "landmesh/io/preview_image.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "landmesh/io/atomic_file.hpp"

namespace landmesh {

PreviewGrid PreviewGrid::fit(double widthMetres, double heightMetres, double minPixel, int maxSide) {
  PreviewGrid g;
  g.pixel = std::max(minPixel, std::max(widthMetres, heightMetres) / maxSide);
  g.width = std::max(1, static_cast<int>(std::ceil(widthMetres / g.pixel - 1e-9)));
  g.height = std::max(1, static_cast<int>(std::ceil(heightMetres / g.pixel - 1e-9)));
  g.heightMetres = heightMetres;
  return g;
}

PreviewPatch paintPreviewPatch(const PreviewGrid& grid, const Rect& core, const TileMesh& mesh,
                               const std::vector<Uv>& uv, const uint8_t* rgb, int tw, int th) {
  PreviewPatch patch;
  // Pixels whose centres (i + 0.5) * pixel lie in [xmin, xmax) and (ymin, ymax].
  auto firstAtOrAbove = [&](double v) { return static_cast<int>(std::ceil(v / grid.pixel - 0.5)); };
  patch.x0 = std::max(0, firstAtOrAbove(core.xmin));
  const int x1 = std::min(grid.width, firstAtOrAbove(core.xmax));
  const auto [py0, y1] = previewRows(grid, core.ymin, core.ymax);
  patch.y0 = py0;
  patch.w = std::max(0, x1 - patch.x0);
  patch.h = std::max(0, y1 - patch.y0);
  patch.rgb.assign(static_cast<std::size_t>(patch.w) * patch.h * 3, 0);
  if (patch.w == 0 || patch.h == 0) return patch;
  // Sun from the north-west, 45 degrees up.
  const double sx = -0.5, sy = 0.5, sz = std::sqrt(0.5);
  for (const Tri& t : mesh.triangles) {
    const Vec3 &a = mesh.positions[t.v[0]], &b = mesh.positions[t.v[1]], &c = mesh.positions[t.v[2]];
    const double area = orient2d(a, b, c);
    if (!(area > 0)) continue;
    const int i0 = std::max(patch.x0, firstAtOrAbove(std::min({a.x, b.x, c.x})));
    const int i1 = std::min(patch.x0 + patch.w - 1, firstAtOrAbove(std::max({a.x, b.x, c.x})));
    const int j0 = std::max(patch.y0, firstAtOrAbove(grid.heightMetres - std::max({a.y, b.y, c.y})));
    const int j1 = std::min(patch.y0 + patch.h - 1, firstAtOrAbove(grid.heightMetres - std::min({a.y, b.y, c.y})));
    if (i0 > i1 || j0 > j1) continue;  // most triangles are smaller than a preview pixel
    const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z, vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    nx /= len, ny /= len, nz /= len;
    const double shade = std::clamp(0.35 + 0.85 * (nx * sx + ny * sy + nz * sz), 0.2, 1.25);
    for (int j = j0; j <= j1; ++j) {
      const Vec3 pRow{0, grid.heightMetres - (j + 0.5) * grid.pixel, 0};
      for (int i = i0; i <= i1; ++i) {
        const Vec3 p{(i + 0.5) * grid.pixel, pRow.y, 0};
        const double w0 = orient2d(b, c, p), w1 = orient2d(c, a, p), w2 = orient2d(a, b, p);
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        double r = 200, g = 200, bl = 200;
        if (rgb && !uv.empty()) {
          const double u = (w0 * uv[t.v[0]].u + w1 * uv[t.v[1]].u + w2 * uv[t.v[2]].u) / area;
          const double v = (w0 * uv[t.v[0]].v + w1 * uv[t.v[1]].v + w2 * uv[t.v[2]].v) / area;
          const int tx = std::clamp(static_cast<int>(u * tw), 0, tw - 1);
          const int ty = std::clamp(static_cast<int>((1.0 - v) * th), 0, th - 1);
          const uint8_t* px = rgb + (static_cast<std::size_t>(ty) * tw + tx) * 3;
          r = px[0], g = px[1], bl = px[2];
        }
        uint8_t* out = patch.rgb.data() + (static_cast<std::size_t>(j - patch.y0) * patch.w + (i - patch.x0)) * 3;
        out[0] = static_cast<uint8_t>(std::clamp(r * shade, 0.0, 255.0));
        out[1] = static_cast<uint8_t>(std::clamp(g * shade, 0.0, 255.0));
        out[2] = static_cast<uint8_t>(std::clamp(bl * shade, 0.0, 255.0));
      }
    }
  }
  return patch;
}

std::string encodePatch(const PreviewPatch& p) {
  int32_t head[4] = {p.x0, p.y0, p.w, p.h};
  std::string s(reinterpret_cast<const char*>(head), sizeof head);
  s.append(reinterpret_cast<const char*>(p.rgb.data()), p.rgb.size());
  return s;
}

bool decodePatch(const std::string& bytes, PreviewPatch* p) {
  int32_t head[4];
  if (bytes.size() < sizeof head) return false;
  std::memcpy(head, bytes.data(), sizeof head);
  if (head[2] < 0 || head[3] < 0 || bytes.size() != sizeof head + static_cast<std::size_t>(head[2]) * head[3] * 3)
    return false;
  p->x0 = head[0], p->y0 = head[1], p->w = head[2], p->h = head[3];
  p->rgb.assign(bytes.begin() + sizeof head, bytes.end());
  return true;
}

std::pair<int, int> previewRows(const PreviewGrid& grid, double ymin, double ymax) {
  auto firstAtOrAbove = [&](double v) { return static_cast<int>(std::ceil(v / grid.pixel - 0.5)); };
  const int y0 = std::max(0, firstAtOrAbove(grid.heightMetres - ymax));
  const int y1 = std::min(grid.height, firstAtOrAbove(grid.heightMetres - ymin));
  return {y0, std::max(y0, y1)};
}

namespace {

void putBigEndian(std::string* out, uint32_t v) {
  const char b[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                     static_cast<char>(v)};
  out->append(b, 4);
}

// A PNG chunk: length, type, data, CRC of type and data.
std::string pngChunk(const char* type, std::string_view data) {
  std::string c;
  putBigEndian(&c, static_cast<uint32_t>(data.size()));
  c.append(type, 4);
  c.append(data);
  uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(type), 4);
  crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size()));
  putBigEndian(&c, static_cast<uint32_t>(crc));
  return c;
}

// Raw deflate (no zlib header) of `in`, level 1, ended by `flush`.
bool rawDeflate(const std::string& in, int flush, std::string* out) {
  z_stream z{};
  if (deflateInit2(&z, 1, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) return false;
  out->resize(deflateBound(&z, in.size()) + 16);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out->data());
  z.avail_out = static_cast<uInt>(out->size());
  const int r = deflate(&z, flush);
  const bool ok = (flush == Z_FINISH ? r == Z_STREAM_END : r == Z_OK) && z.avail_in == 0;
  out->resize(out->size() - z.avail_out);
  deflateEnd(&z);
  return ok;
}

}  // namespace

Status encodePngBand(const uint8_t* rgb, int width, int rows, PngBand* band) {
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  std::string raw;
  raw.resize(static_cast<std::size_t>(rows) * (stride + 1));
  for (int j = 0; j < rows; ++j) {
    char* out = raw.data() + static_cast<std::size_t>(j) * (stride + 1);
    const uint8_t* in = rgb + static_cast<std::size_t>(j) * stride;
    out[0] = 1;  // Sub: each byte less the one of the pixel before
    for (std::size_t k = 0; k < stride; ++k) out[1 + k] = static_cast<char>(in[k] - (k >= 3 ? in[k - 3] : 0));
  }
  std::string deflated;
  if (!rawDeflate(raw, Z_SYNC_FLUSH, &deflated)) return Status::runtime("PNG encoding failed: zlib");
  band->rows = rows;
  band->idat = pngChunk("IDAT", deflated);
  band->adler = static_cast<uint32_t>(adler32(1L, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uInt>(raw.size())));
  band->rawBytes = raw.size();
  return Status::ok();
}

std::string pngHead(int width, int height) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  putBigEndian(&ihdr, static_cast<uint32_t>(width));
  putBigEndian(&ihdr, static_cast<uint32_t>(height));
  ihdr.append("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, adaptive filtering, not interlaced
  png += pngChunk("IHDR", ihdr);
  png += pngChunk("IDAT", std::string("\x78\x01", 2));  // zlib header: deflate, 32 KB window, fastest
  return png;
}

uint32_t combinePngAdler(uint32_t adler, const PngBand& next) {
  return static_cast<uint32_t>(adler32_combine64(adler, next.adler, static_cast<z_off64_t>(next.rawBytes)));
}

std::string pngTail(uint32_t adler) {
  std::string last("\x03\x00", 2);  // the final (empty, fixed-Huffman) deflate block
  putBigEndian(&last, adler);
  return pngChunk("IDAT", last) + pngChunk("IEND", "");
}

std::string packPngBand(const PngBand& band) {
  std::string s = "band " + std::to_string(band.rows) + " " + std::to_string(band.adler) + " " +
                  std::to_string(band.rawBytes) + " " + std::to_string(checksum64(band.idat)) + "\n";
  return s + band.idat;
}

bool unpackPngBand(const std::string& bytes, PngBand* band) {
  const std::size_t eol = bytes.find('\n');
  if (eol == std::string::npos) return false;
  int rows = 0;
  unsigned long adler = 0;
  unsigned long long raw = 0, sum = 0;
  if (std::sscanf(bytes.substr(0, eol).c_str(), "band %d %lu %llu %llu", &rows, &adler, &raw, &sum) != 4) return false;
  band->idat = bytes.substr(eol + 1);
  if (checksum64(band->idat) != sum) return false;
  band->rows = rows;
  band->adler = static_cast<uint32_t>(adler);
  band->rawBytes = raw;
  return true;
}

Status encodePng(const std::vector<uint8_t>& rgb, int width, int height, std::string* png) {
  if (width < 1 || height < 1 || rgb.size() < std::size_t(width) * std::size_t(height) * 3)
    return Status::runtime("PNG encoding failed: the image is smaller than " + std::to_string(width) + " x " +
                           std::to_string(height) + " RGB pixels");
  PngBand band;
  LANDMESH_RETURN_IF_ERROR(encodePngBand(rgb.data(), width, height, &band));
  *png = pngHead(width, height) + band.idat + pngTail(combinePngAdler(1, band));
  return Status::ok();
}

}  // namespace landmesh
