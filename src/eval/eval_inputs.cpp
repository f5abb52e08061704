#include "eval_inputs.hpp"

#include <gdal_priv.h>
#include <turbojpeg.h>

#include <cmath>
#include <memory>

#include "obj_reader.hpp"

namespace landmesh::eval {
namespace {

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

std::string gdalMessage() {
  const char* m = CPLGetLastErrorMsg();
  return (m && *m) ? std::string(": ") + m : std::string();
}

Status openRaster(const std::string& path, const char* what, DatasetPtr* ds) {
  GDALAllRegister();
  CPLErrorReset();
  ds->reset(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!*ds) return Status::badInput(path + ": cannot open " + what + gdalMessage());
  if ((*ds)->GetRasterCount() < 1) return Status::badInput(path + ": " + what + " has no raster band");
  return Status::ok();
}

Status readGeoTransform(GDALDataset* ds, const std::string& path, double geo[6]) {
  if (ds->GetGeoTransform(geo) != CE_None) return Status::badInput(path + ": no geotransform");
  if (geo[2] != 0.0 || geo[4] != 0.0) return Status::badInput(path + ": rotated geotransforms are not supported");
  if (!(geo[1] > 0.0) || !(geo[5] < 0.0)) return Status::badInput(path + ": geotransform is not north-up");
  return Status::ok();
}

}  // namespace

Status readSampledDsm(const std::string& path, int64_t sampling, SampledDsm* out) {
  if (sampling < 1) return Status::badInput("sampling " + std::to_string(sampling) + " must be >= 1");
  DatasetPtr ds;
  LANDMESH_RETURN_IF_ERROR(openRaster(path, "DSM", &ds));
  LANDMESH_RETURN_IF_ERROR(readGeoTransform(ds.get(), path, out->geo));
  GDALRasterBand* band = ds->GetRasterBand(1);
  const int64_t W = ds->GetRasterXSize(), H = ds->GetRasterYSize();
  const int64_t s = sampling;
  out->frame = RasterFrame{W, H, s, out->geo[1], -out->geo[5]};
  out->Ws = (W + s - 1) / s;
  out->Hs = (H + s - 1) / s;
  int hasNodata = 0;
  const double nodata = band->GetNoDataValue(&hasNodata);
  // A Float32 band stores the nodata value rounded to float.
  const double nodataF = static_cast<double>(static_cast<float>(nodata));
  auto isValid = [&](double v) { return std::isfinite(v) && !(hasNodata && (v == nodata || v == nodataF)); };
  // Heights are stored values times the band's scale plus its offset.
  const double scale = band->GetScale(), offset = band->GetOffset();

  out->z.assign(static_cast<size_t>(out->Ws * out->Hs), std::nan(""));
  out->xs.resize(static_cast<size_t>(out->Ws));
  out->ys.resize(static_cast<size_t>(out->Hs));
  for (int64_t i = 0; i < out->Ws; ++i) out->xs[static_cast<size_t>(i)] = out->frame.columnX(i);
  for (int64_t j = 0; j < out->Hs; ++j) out->ys[static_cast<size_t>(j)] = out->frame.rowY(j);

  std::vector<double> strip(static_cast<size_t>(W * s));
  std::vector<double> sum(static_cast<size_t>(out->Ws));
  std::vector<int64_t> count(static_cast<size_t>(out->Ws));
  for (int64_t j = 0; j < out->Hs; ++j) {
    const int64_t r0 = j * s, rows = std::min(H, r0 + s) - r0;
    CPLErrorReset();
    if (band->RasterIO(GF_Read, 0, static_cast<int>(r0), static_cast<int>(W), static_cast<int>(rows), strip.data(),
                       static_cast<int>(W), static_cast<int>(rows), GDT_Float64, 0, 0, nullptr) != CE_None)
      return Status::badInput(path + ": cannot read rows " + std::to_string(r0) + ".." +
                              std::to_string(r0 + rows - 1) + gdalMessage());
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(count.begin(), count.end(), 0);
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t c = 0; c < W; ++c) {
        double v = strip[static_cast<size_t>(r * W + c)];
        if (!isValid(v)) continue;
        sum[static_cast<size_t>(c / s)] += v * scale + offset;
        ++count[static_cast<size_t>(c / s)];
      }
    for (int64_t i = 0; i < out->Ws; ++i)
      if (count[static_cast<size_t>(i)] > 0)
        out->z[static_cast<size_t>(j * out->Ws + i)] =
            sum[static_cast<size_t>(i)] / static_cast<double>(count[static_cast<size_t>(i)]);
  }
  return Status::ok();
}

Status readOrtho(const std::string& path, RgbImage* out) {
  DatasetPtr ds;
  LANDMESH_RETURN_IF_ERROR(openRaster(path, "orthophoto", &ds));
  LANDMESH_RETURN_IF_ERROR(readGeoTransform(ds.get(), path, out->geo));
  out->width = ds->GetRasterXSize();
  out->height = ds->GetRasterYSize();
  const size_t n = static_cast<size_t>(out->width) * static_cast<size_t>(out->height);
  out->rgb.assign(n * 3, 0);
  const int bands = ds->GetRasterCount() >= 3 ? 3 : 1;
  std::vector<uint8_t> plane(n);
  for (int b = 0; b < bands; ++b) {
    CPLErrorReset();
    if (ds->GetRasterBand(b + 1)->RasterIO(GF_Read, 0, 0, out->width, out->height, plane.data(), out->width,
                                           out->height, GDT_Byte, 0, 0, nullptr) != CE_None)
      return Status::badInput(path + ": cannot read band " + std::to_string(b + 1) + gdalMessage());
    for (size_t k = 0; k < n; ++k)
      for (int c = (bands == 1 ? 0 : b); c < (bands == 1 ? 3 : b + 1); ++c) out->rgb[k * 3 + static_cast<size_t>(c)] = plane[k];
  }
  return Status::ok();
}

Status decodeJpegFile(const std::string& path, RgbImage* out) {
  std::string data;
  LANDMESH_RETURN_IF_ERROR(readWholeFile(path, &data));
  tjhandle h = tjInitDecompress();
  if (!h) return Status::runtime(path + ": cannot start the JPEG decoder");
  auto* bytes = reinterpret_cast<unsigned char*>(data.data());
  int w = 0, ht = 0, subsamp = 0, colorspace = 0;
  Status st;
  if (tjDecompressHeader3(h, bytes, static_cast<unsigned long>(data.size()), &w, &ht, &subsamp, &colorspace) != 0) {
    st = Status::badInput(path + ": not a JPEG: " + tjGetErrorStr2(h));
  } else {
    out->width = w;
    out->height = ht;
    out->rgb.assign(static_cast<size_t>(w) * static_cast<size_t>(ht) * 3, 0);
    if (tjDecompress2(h, bytes, static_cast<unsigned long>(data.size()), out->rgb.data(), w, 0, ht, TJPF_RGB,
                      TJFLAG_ACCURATEDCT) != 0 &&
        tjGetErrorCode(h) != TJERR_WARNING)
      st = Status::badInput(path + ": broken JPEG: " + tjGetErrorStr2(h));
  }
  tjDestroy(h);
  return st;
}

}  // namespace landmesh::eval
