#include "run_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "landmesh/pipeline/tile_stages.hpp"

namespace landmesh {

void RunTotals::add(const TileResult& r) {
  std::lock_guard lock(mutex_);
  const auto i = static_cast<std::size_t>(plan_.indexOf(r.key));
  if (!present_[i]) ++done_;
  present_[i] = true;
  results_[i] = r;
}

void RunTotals::noteWaiting(std::size_t waiting, std::size_t heldBytes) {
  std::lock_guard lock(mutex_);
  maxWaiting_ = std::max(maxWaiting_, waiting);
  maxHeldBytes_ = std::max(maxHeldBytes_, heldBytes);
}

void RunTotals::noteSpilled() {
  std::lock_guard lock(mutex_);
  ++spilled_;
}

void RunTotals::fatal(const Status& s) {
  std::lock_guard lock(mutex_);
  if (fatal_.isOk()) fatal_ = s;
}

int64_t RunTotals::done() const {
  std::lock_guard lock(mutex_);
  return done_;
}

bool RunTotals::present(int64_t index) const {
  std::lock_guard lock(mutex_);
  return present_[static_cast<std::size_t>(index)];
}

int64_t RunTotals::failed() const {
  std::lock_guard lock(mutex_);
  int64_t n = 0;
  for (std::size_t i = 0; i < results_.size(); ++i) n += present_[i] && !results_[i].status.isOk();
  return n;
}

Status RunTotals::fatalStatus() const {
  std::lock_guard lock(mutex_);
  return fatal_;
}

std::vector<TileResult> RunTotals::results() const {
  std::lock_guard lock(mutex_);
  return results_;
}

std::size_t RunTotals::maxWaiting() const {
  std::lock_guard lock(mutex_);
  return maxWaiting_;
}

Status RunTotals::failureStatus() const {
  std::lock_guard lock(mutex_);
  int64_t failed = 0;
  std::string first;
  for (std::size_t i = 0; i < results_.size(); ++i) {
    if (present_[i] && !results_[i].status.isOk()) {
      if (failed++ == 0) first = results_[i].status.message();
    }
  }
  if (failed == 0) return Status::ok();
  return Status::runtime(std::to_string(failed) + " of " + std::to_string(results_.size()) +
                         " tiles failed (see report.json); first: " + first);
}

double RunTotals::zmin() const {
  std::lock_guard lock(mutex_);
  double z = INFINITY;
  for (std::size_t i = 0; i < results_.size(); ++i)
    if (present_[i] && results_[i].status.isOk() && results_[i].trianglesOut > 0) z = std::min(z, results_[i].zmin);
  return std::isfinite(z) ? z : 0.0;
}

double RunTotals::zmax() const {
  std::lock_guard lock(mutex_);
  double z = -INFINITY;
  for (std::size_t i = 0; i < results_.size(); ++i)
    if (present_[i] && results_[i].status.isOk() && results_[i].trianglesOut > 0) z = std::max(z, results_[i].zmax);
  return std::isfinite(z) ? z : 0.0;
}

std::vector<std::string> RunTotals::writtenTileNames() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> names;
  for (std::size_t i = 0; i < results_.size(); ++i)
    if (present_[i] && results_[i].status.isOk()) names.push_back(results_[i].key.name());
  return names;
}

nlohmann::json RunTotals::tilesJson(nlohmann::json* report) const {
  std::lock_guard lock(mutex_);
  nlohmann::json list = nlohmann::json::array(), failed = nlohmann::json::array();
  int64_t in = 0, out = 0, samples = 0, filled = 0, open = 0;
  double sumSq = 0, maxErr = 0;
  StageSeconds stages;
  for (std::size_t i = 0; i < results_.size(); ++i) {
    if (!present_[i]) continue;
    const TileResult& r = results_[i];
    const PixelRect core = plan_.core(r.key);
    nlohmann::json t = {{"name", r.key.name()}, {"row", r.key.row}, {"col", r.key.col},
                        {"core", {core.x0, core.y0, core.x1, core.y1}}};
    if (!r.status.isOk()) {
      failed.push_back({{"tile", r.key.name()}, {"reason", r.status.message()}});
      t["failed"] = r.status.message();
    } else {
      t["triangles_in"] = r.trianglesIn;
      t["triangles_out"] = r.trianglesOut;
      t["rmse"] = r.error.rmse;
      t["max_error"] = r.error.max;
      t["filled_pixels"] = r.filledPixels;
      t["open_pixels"] = r.openPixels;
      filled += r.filledPixels;
      open += r.openPixels;
      in += r.trianglesIn;
      out += r.trianglesOut;
      samples += r.error.samples;
      sumSq += r.error.rmse * r.error.rmse * static_cast<double>(r.error.samples);
      maxErr = std::max(maxErr, r.error.max);
    }
    stages += r.seconds;
    list.push_back(std::move(t));
  }
  (*report)["tiles"] = {{"count", plan_.tileCount()}, {"done", done_ - static_cast<int64_t>(failed.size())},
                        {"failed", failed}, {"max_waiting_for_neighbours", maxWaiting_},
                        {"max_waiting_mb", static_cast<double>(maxHeldBytes_) / (1 << 20)}, {"spilled", spilled_}};
  (*report)["triangles_in"] = in;
  (*report)["triangles_out"] = out;
  (*report)["reduction"] = in > 0 ? 1.0 - static_cast<double>(out) / static_cast<double>(in) : 0.0;
  (*report)["rmse"] = samples > 0 ? std::sqrt(sumSq / static_cast<double>(samples)) : 0.0;
  (*report)["max_error"] = maxErr;
  (*report)["error_samples"] = samples;
  (*report)["holes"] = {{"filled_pixels", filled}, {"open_pixels", open}};
  (*report)["stage_thread_seconds"] = {{"read", stages.read},         {"mesh", stages.mesh},
                                       {"simplify", stages.simplify}, {"cut", stages.cut},
                                       {"stitch", stages.stitch},     {"texture", stages.texture},
                                       {"write", stages.write},       {"globe", stages.globe}};
  return list;
}

nlohmann::json planToJson(const TilePlan& p) {
  return {{"W", p.W},   {"H", p.H},   {"C", p.params.tileSize}, {"mu", p.params.overlap}, {"s", p.params.sampling},
          {"Cs", p.Cs}, {"Ws", p.Ws}, {"Hs", p.Hs},             {"Nw", p.Nw},             {"Nh", p.Nh},
          {"C0", p.C0}, {"C1", p.C1}, {"C2", p.C2},             {"C3", p.C3},             {"tiles", p.tileCount()}};
}

nlohmann::json inputToJson(const RasterInfo& r) {
  nlohmann::json j = {{"path", r.path},
                      {"width", r.width},
                      {"height", r.height},
                      {"bands", r.bands},
                      {"type", r.dataType},
                      {"crs", r.crsName.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.crsName)},
                      {"pixel_size", {r.pixelWidth(), r.pixelHeight()}},
                      {"bounds", {r.west(), r.south(), r.east(), r.north()}}};
  j["nodata"] = r.hasNodata ? nlohmann::json(r.nodata) : nlohmann::json(nullptr);
  if (r.bands == 1) j["height_scale_offset"] = {r.scale, r.offset};  // height = stored * scale + offset
  return j;
}

nlohmann::json runFingerprint(const RunContext& ctx) {
  auto file = [](const std::string& path) -> nlohmann::json {
    if (path.empty()) return nullptr;
    std::error_code ec;
    const auto abs = std::filesystem::absolute(path, ec);
    const auto size = std::filesystem::file_size(path, ec);
    const auto mtime = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
    return {{"path", abs.string()}, {"bytes", static_cast<int64_t>(size)}, {"mtime", static_cast<int64_t>(mtime)}};
  };
  const RunConfig& c = ctx.config;
  nlohmann::json simplify = {c.simplify, c.simplifyOptions.maxError, c.simplifyOptions.ratio,
                             c.simplifyOptions.colorWeight};
  // Named only when not the default, so that earlier runs' folders still resume.
  if (c.simplifyOptions.method != SimplifyMethod::kImproved) simplify.push_back(simplifyMethodName(c.simplifyOptions.method));
  nlohmann::json fingerprint = {{"version", LANDMESH_VERSION},
          {"dsm", file(c.dsmPath)},
          {"ortho", file(c.orthoPath)},
          {"tiling", {c.tiling.tileSize, c.tiling.overlap, c.tiling.sampling}},
          {"simplify", simplify},
          {"stitch_epsilon", c.stitchOptions.epsilon},
          {"formats", formatNames(c.formats)},
          {"glb_compression", glbCompressionName(c.glb)},
          {"jpeg_quality", c.jpegQuality}};
  if (c.fillHoles > 0) fingerprint["fill_holes"] = c.fillHoles;
  if (!c.geo.crs.empty()) fingerprint["crs"] = c.geo.crs;
  if (!c.geo.verticalCrs.empty()) fingerprint["vertical_crs"] = c.geo.verticalCrs;
  return fingerprint;
}

double peakRssMb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream in(line.substr(6));
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
  }
  return 0.0;
}

nlohmann::json buildReport(const RunContext& ctx, const RunTotals& totals, int threads, std::size_t tokens,
                           double seconds) {
  const RunConfig& c = ctx.config;
  nlohmann::json report;
  report["version"] = LANDMESH_VERSION;
  report["command"] = c.commandLine;
  report["inputs"] = {{"dsm", inputToJson(ctx.dsm)},
                      {"ortho", ctx.ortho ? inputToJson(*ctx.ortho) : nlohmann::json(nullptr)}};
  nlohmann::json options = {{"tile_size", c.tiling.tileSize},
                            {"overlap", c.tiling.overlap},
                            {"sampling", c.tiling.sampling},
                            {"simplify", c.simplify},
                            {"simplify_method", simplifyMethodName(c.simplifyOptions.method)},
                            {"formats", formatNames(c.formats)},
                            {"glb_compression", glbCompressionName(c.glb)},
                            {"threads", threads},
                            {"dense_tiles", tokens},
                            {"jpeg_quality", c.jpegQuality},
                            {"color_weight", c.simplifyOptions.colorWeight},
                            {"stitch_epsilon", c.stitchOptions.epsilon},
                            {"fill_holes", c.fillHoles},
                            {"crs", c.geo.crs.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.geo.crs)},
                            {"vertical_crs",
                             c.geo.verticalCrs.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.geo.verticalCrs)}};
  if (c.simplifyOptions.ratio > 0) {
    options["ratio"] = c.simplifyOptions.ratio;
    options["max_error"] = nullptr;
  } else {
    options["max_error"] = c.simplifyOptions.maxError;
    options["ratio"] = nullptr;
  }
  report["options"] = options;
  report["plan"] = planToJson(ctx.plan);
  report["plan"]["stream_order"] = ctx.streamsByColumns() ? "columns" : "rows";
  report["origin"] = {ctx.origin[0], ctx.origin[1], ctx.origin[2]};
  report["crs"] = ctx.dsm.crsName.empty() ? nlohmann::json(nullptr) : nlohmann::json(ctx.dsm.crsName);
  // 3D Tiles: how (E, N, height) reached the globe; the other formats keep
  // the DSM's own coordinates and heights.
  report["georeference"] = nullptr;
  if (ctx.globe) {
    const Georeference& g = *ctx.globe;
    report["georeference"] = {{"horizontal_crs", g.horizontal},
                              {"vertical_crs", g.vertical},
                              {"vertical_crs_from", g.verticalSource},
                              {"to", "EPSG:4978 (WGS 84 earth-centred, earth-fixed)"},
                              {"operation", g.operation},
                              {"operation_accuracy_m", g.accuracy >= 0 ? nlohmann::json(g.accuracy) : nlohmann::json(nullptr)},
                              {"grids", g.grids}};
  }
  nlohmann::json list = totals.tilesJson(&report);
  nlohmann::json stages = report["stage_thread_seconds"];
  report.erase("stage_thread_seconds");
  report["seconds"] = {{"total", seconds}, {"per_stage_thread_seconds", stages}};
  // --ratio: how the budget was shared (ratio_budget.hpp).
  if (!ctx.ratioBudget.tiles.empty()) {
    report["ratio_budget"] = {{"bound_m", ctx.ratioBudget.bound}, {"triangles", ctx.ratioBudget.triangles}};
    report["seconds"]["per_stage_thread_seconds"]["ratio_budget"] = ctx.ratioBudgetSeconds;
  }
  report["peak_rss_mb"] = peakRssMb();
  report["tile_list"] = std::move(list);
  return report;
}

std::string summaryLine(const RunContext& ctx, const RunTotals& totals, double seconds) {
  nlohmann::json r;
  totals.tilesJson(&r);
  const double mpx = static_cast<double>(ctx.dsm.width) * static_cast<double>(ctx.dsm.height) / 1e6;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%lld tiles (%zu failed), %lld -> %lld triangles (%.2f %% removed), max error %.3f m, rmse %.3f m, "
                "%.2f s, %.1f Mpx/s, peak %.0f MB",
                static_cast<long long>(ctx.plan.tileCount()), r["tiles"]["failed"].size(),
                static_cast<long long>(r["triangles_in"].get<int64_t>()),
                static_cast<long long>(r["triangles_out"].get<int64_t>()), 100.0 * r["reduction"].get<double>(),
                r["max_error"].get<double>(), r["rmse"].get<double>(), seconds, mpx / std::max(seconds, 1e-9),
                peakRssMb());
  std::string line = buf;
  // A budget the simplifier could not meet: say so rather than let a
  // script find it out.
  const double ratio = ctx.config.simplify ? ctx.config.simplifyOptions.ratio : 0.0;
  const double in = double(r["triangles_in"].get<int64_t>()), out = double(r["triangles_out"].get<int64_t>());
  if (in == 0 && r["tiles"]["failed"].empty())
    line += "; no triangle: the DSM has no cell of 2 x 2 pixels with three valid heights (all nodata, or one row or column)";
  if (ratio > 0 && in > 0 && out > 1.02 * ratio * in) {
    std::snprintf(buf, sizeof buf, "; --ratio %g not reached: %.3g kept (nodata outlines stay exact", ratio, out / in);
    line += buf;
    if (!ctx.ratioBudget.tiles.empty()) {  // the shared budget: a tile keeps triangles rather than go past the run's bound
      std::snprintf(buf, sizeof buf, ", and tiles keep to the bound, %.3g m", ctx.ratioBudget.bound);
      line += buf;
    }
    line += ")";
  }
  return line;
}

}  // namespace landmesh
