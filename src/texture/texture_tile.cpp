#include "landmesh/texture/texture_tile.hpp"

#include <turbojpeg.h>

namespace landmesh {
namespace {

// One TurboJPEG handle per thread and direction, destroyed with the thread.
class JpegHandle {
 public:
  explicit JpegHandle(bool compress) : handle_(compress ? tjInitCompress() : tjInitDecompress()) {}
  ~JpegHandle() {
    if (handle_) tjDestroy(handle_);
  }
  JpegHandle(const JpegHandle&) = delete;
  JpegHandle& operator=(const JpegHandle&) = delete;
  tjhandle get() const { return handle_; }

 private:
  tjhandle handle_;
};

std::string tjMessage(tjhandle h) { return h ? tjGetErrorStr2(h) : "cannot create a TurboJPEG handle"; }

}  // namespace

std::vector<Uv> projectTextureCoordinates(const TileMesh& mesh, const Rect& core) {
  std::vector<Uv> uv(mesh.positions.size());
  const double w = core.xmax - core.xmin, h = core.ymax - core.ymin;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    uv[i] = {static_cast<float>((p.x - core.xmin) / w), static_cast<float>((p.y - core.ymin) / h)};
  }
  return uv;
}

Status encodeJpeg(const uint8_t* rgb, int width, int height, int quality, std::vector<uint8_t>* out) {
  thread_local JpegHandle handle(true);
  if (!handle.get()) return Status::runtime(tjMessage(nullptr));
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  if (tjCompress2(handle.get(), rgb, width, 0, height, TJPF_RGB, &buffer, &size, TJSAMP_420, quality,
                  TJFLAG_FASTDCT) != 0) {
    Status s = Status::runtime("JPEG encoding failed: " + tjMessage(handle.get()));
    tjFree(buffer);
    return s;
  }
  out->assign(buffer, buffer + size);
  tjFree(buffer);
  return Status::ok();
}

Status decodeJpeg(const std::vector<uint8_t>& jpeg, std::vector<uint8_t>* rgb, int* width, int* height) {
  thread_local JpegHandle handle(false);
  if (!handle.get()) return Status::runtime(tjMessage(nullptr));
  int w = 0, h = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(handle.get(), jpeg.data(), jpeg.size(), &w, &h, &subsamp, &colorspace) != 0)
    return Status::runtime("not a JPEG: " + tjMessage(handle.get()));
  rgb->resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  if (tjDecompress2(handle.get(), jpeg.data(), jpeg.size(), rgb->data(), w, 0, h, TJPF_RGB, 0) != 0)
    return Status::runtime("JPEG decoding failed: " + tjMessage(handle.get()));
  *width = w;
  *height = h;
  return Status::ok();
}

}  // namespace landmesh
