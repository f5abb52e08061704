// Benchmark of step 3 (simplifyGrid / simplifyTile) against two references at the same
// triangle budget: meshoptimizer's meshopt_simplify (0.18) and a plain heap
// QEM without the paper's improvements (SimplifyMethod::kPlainHeap).
//
// Inputs: one 512 x 512 tile of the synthetic town (0.2 m) and the real
// DSMs of ../shared/data when present. Per input and method it prints input
// triangles, output triangles, the measured vertical RMSE and maximum error
// against every covered DSM pixel, flipped (or zero-area) triangles seen
// from above, seconds of the simplify step, and million input pixels per
// second per core (single-threaded), and how much the process's peak RSS grew
// during the simplify call (the step's working memory on top of its input
// mesh, which the caller already holds). A human table on stdout.
// landmesh's rows run simplifyGrid, as the pipeline does (the grid mesh's
// triangles are read from the grid, never built); the references and the
// plain heap start from the grid mesh, built outside their timing.
//
// Every row, and the work counters of landmesh's rows, are appended as JSON
// lines to bench/results/simplify.jsonl (format in bench/README.md; --json
// elsewhere, --no-record for none).
//
// Usage: simplify_bench [--ratio F] [--max-error M] [--town-size N]
//                       [--data DIR] [--wireframe OUT.ppm] [--wireframe-scale S]
//                       [--repeat K] [--only SUBSTR] [--methods LIST]
//                       [--label TEXT] [--json FILE | --no-record] [--commit ID]
// --only keeps the inputs whose name contains SUBSTR; --methods is a comma
// list of ratio,plain,meshopt,maxerror,greedy,greedyratio,paper (default:
// the first four; greedy and greedyratio are --simplify-method greedy at the
// bound and at the budget, paper --simplify-method paper at the bound, with
// its counters). Seconds are the best
// wall time of K runs; "cpu s" is the best thread CPU time (the machine is
// shared: CPU time is the steadier measure, Mpx/s/core is computed from it).
// --wireframe writes the town tile's landmesh result (max-error mode) as a
// wireframe over a hillshade, binary PPM, S image pixels per grid pixel
// (default 2; scripts/render_simplify_wireframe.sh turns it into a PNG).
#include <gdal.h>
#include <meshoptimizer.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "landmesh/core/vertical_error.hpp"
#include "landmesh/grid/grid_mesh.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/synth/town_generator.hpp"

namespace {

using namespace landmesh;

struct Input {
  std::string name;
  HeightGrid grid;
};

HeightGrid townTile(int size) {
  TownOptions t;
  t.width = 4 * size;
  t.height = 4 * size;
  HeightGrid g;
  g.width = g.height = size;
  g.z.resize(static_cast<std::size_t>(size) * size);
  const int64_t x0 = size, y0 = size;  // a tile away from the raster's edge
  renderTownHeights(t, x0, y0, size, size, g.z.data());
  for (float& z : g.z)
    if (z == kTownNodata) z = NAN;
  std::vector<uint8_t> rgb(g.z.size() * 3);
  renderTownColors(t, x0, y0, size, size, rgb.data());
  g.colors.resize(g.z.size());
  for (std::size_t k = 0; k < g.colors.size(); ++k)
    g.colors[k] = {rgb[3 * k] / 255.0f, rgb[3 * k + 1] / 255.0f, rgb[3 * k + 2] / 255.0f};
  for (int i = 0; i < size; ++i) g.xs.push_back((x0 + i + 0.5) * t.pixelSize);
  for (int j = 0; j < size; ++j) g.ys.push_back((t.height - y0 - j - 0.5) * t.pixelSize);
  return g;
}

bool readDsm(const std::string& dsm, const std::string& ortho, HeightGrid* g) {
  GDALDatasetH ds = GDALOpen(dsm.c_str(), GA_ReadOnly);
  if (!ds) return false;
  const int w = GDALGetRasterXSize(ds), h = GDALGetRasterYSize(ds);
  double gt[6];
  GDALGetGeoTransform(ds, gt);
  GDALRasterBandH b = GDALGetRasterBand(ds, 1);
  int has = 0;
  const double nd = GDALGetRasterNoDataValue(b, &has);
  g->width = w;
  g->height = h;
  g->z.resize(static_cast<std::size_t>(w) * h);
  const bool ok = GDALRasterIO(b, GF_Read, 0, 0, w, h, g->z.data(), w, h, GDT_Float32, 0, 0) == CE_None;
  GDALClose(ds);
  if (!ok) return false;
  for (float& z : g->z)
    if ((has && z == float(nd)) || !std::isfinite(z)) z = NAN;
  for (int i = 0; i < w; ++i) g->xs.push_back((i + 0.5) * gt[1]);
  for (int j = 0; j < h; ++j) g->ys.push_back((h - j - 0.5) * -gt[5]);
  if (ortho.empty()) return true;
  GDALDatasetH o = GDALOpen(ortho.c_str(), GA_ReadOnly);
  if (!o) return true;
  std::vector<uint8_t> rgb(g->z.size() * 3);
  int bands[3] = {1, 2, 3};
  if (GDALDatasetRasterIO(o, GF_Read, 0, 0, w, h, rgb.data(), w, h, GDT_Byte, 3, bands, 3, 3 * w, 1) == CE_None) {
    g->colors.resize(g->z.size());
    for (std::size_t k = 0; k < g->colors.size(); ++k)
      g->colors[k] = {rgb[3 * k] / 255.0f, rgb[3 * k + 1] / 255.0f, rgb[3 * k + 2] / 255.0f};
  }
  GDALClose(o);
  return true;
}

TileMesh meshoptSimplify(const TileMesh& in, double ratio) {
  std::vector<float> pos(in.positions.size() * 3);
  const Vec3 o = in.positions.empty() ? Vec3{} : in.positions[0];
  for (std::size_t v = 0; v < in.positions.size(); ++v) {
    pos[3 * v] = float(in.positions[v].x - o.x);
    pos[3 * v + 1] = float(in.positions[v].y - o.y);
    pos[3 * v + 2] = float(in.positions[v].z - o.z);
  }
  std::vector<unsigned> idx;
  idx.reserve(in.triangles.size() * 3);
  for (const Tri& t : in.triangles) idx.insert(idx.end(), {t.v[0], t.v[1], t.v[2]});
  std::vector<unsigned> out(idx.size());
  const std::size_t target = std::size_t(std::llround(ratio * double(in.triangles.size()))) * 3;
  float err = 0;
  const std::size_t n =
      meshopt_simplify(out.data(), idx.data(), idx.size(), pos.data(), in.positions.size(), 12, target, 1.0f, 0, &err);
  TileMesh m;
  m.positions = in.positions;
  for (std::size_t k = 0; k + 2 < n; k += 3) m.triangles.push_back({{out[k], out[k + 1], out[k + 2]}});
  return m;
}

struct Row {
  std::string input, method;
  int64_t pixels = 0, trisIn = 0, trisOut = 0, flipped = 0;
  double rmse = 0, maxErr = 0, seconds = 0, cpuSeconds = 0;
  double peakMb = 0;  // growth of the process's peak RSS during the first run (0 when the peak was already higher)
};

// Peak resident set (VmHWM) and current resident set (VmRSS) in MB, Linux.
double procStatusMb(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::strlen(key))) / 1024.0;
  return 0;
}

// Resets VmHWM to the current RSS (Linux >= 4.0), so that each run's peak can be read.
void resetPeakRss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}

int64_t countFlipped(const TileMesh& m) {
  int64_t f = 0;
  for (const Tri& t : m.triangles)
    f += !(orient2d(m.positions[t.v[0]], m.positions[t.v[1]], m.positions[t.v[2]]) > 0);
  return f;
}

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

template <class F>
Row runOne(const Input& in, const std::string& method, int repeat, F&& simplify) {
  const TileMesh grid = buildGridMesh(in.grid);
  TileMesh out;
  double best = 1e30, bestCpu = 1e30, peakMb = 0;
  for (int r = 0; r < repeat; ++r) {
    // The grid mesh is copied, and the last result freed, before the clock
    // starts; a method that does not take the copy leaves it to be freed
    // after the clock stops (landmesh reads the grid, not its mesh).
    TileMesh copy = grid;
    out = TileMesh{};
    resetPeakRss();
    const double before = procStatusMb("VmRSS:");
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    out = simplify(in.grid, copy);
    bestCpu = std::min(bestCpu, threadCpuSeconds() - c0);
    if (r == 0) peakMb = std::max(0.0, procStatusMb("VmHWM:") - before);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const Rect all{in.grid.xs.front() - 1, in.grid.ys.back() - 1, in.grid.xs.back() + 1, in.grid.ys.front() + 1};
  const VerticalError e = measureVerticalError(out, in.grid, all);
  Row row;
  row.input = in.name;
  row.method = method;
  row.pixels = int64_t(in.grid.width) * in.grid.height;
  row.trisIn = int64_t(grid.triangles.size());
  row.trisOut = int64_t(out.triangles.size());
  row.flipped = countFlipped(out);
  row.rmse = e.rmse;
  row.maxErr = e.max;
  row.seconds = best;
  row.cpuSeconds = bestCpu;
  row.peakMb = peakMb;
  return row;
}

// Wireframe of `m` over a hillshade of `g`, `scale` image pixels per grid pixel, binary PPM.
bool writeWireframe(const HeightGrid& g, const TileMesh& m, const std::string& path, int scale) {
  const int W = g.width * scale, H = g.height * scale;
  std::vector<uint8_t> img(std::size_t(W) * H * 3);
  const double px = g.xs[1] - g.xs[0];
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int i = std::min(x / scale, g.width - 2), j = std::min(y / scale, g.height - 2);
      const float z = g.at(i, j), zx = g.at(i + 1, j), zy = g.at(i, j + 1);
      double shade = 0.35;
      if (!std::isnan(z) && !std::isnan(zx) && !std::isnan(zy)) {
        const double nx = -(zx - z) / px, ny = (zy - z) / px;  // image y points south
        shade = std::clamp((nx * -0.5 + ny * 0.5 + 1.0) / std::sqrt(nx * nx + ny * ny + 1.0) * 0.55, 0.15, 0.95);
      } else {
        shade = 0.05;
      }
      shade = std::round(shade * 10) / 10;  // few grey levels: the PNG stays small despite sensor noise
      uint8_t* p = &img[(std::size_t(y) * W + x) * 3];
      p[0] = p[1] = p[2] = uint8_t(255 * shade);
    }
  auto toImage = [&](const Vec3& v, double* ix, double* iy) {
    *ix = (v.x - g.xs.front()) / px * scale + scale / 2.0;
    *iy = (g.ys.front() - v.y) / px * scale + scale / 2.0;
  };
  for (const Tri& t : m.triangles)
    for (int e = 0; e < 3; ++e) {
      double x0, y0, x1, y1;
      toImage(m.positions[t.v[e]], &x0, &y0);
      toImage(m.positions[t.v[(e + 1) % 3]], &x1, &y1);
      const int steps = int(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
      for (int s = 0; s <= steps; ++s) {
        const int x = int(x0 + (x1 - x0) * s / steps), y = int(y0 + (y1 - y0) * s / steps);
        if (x < 0 || y < 0 || x >= W || y >= H) continue;
        uint8_t* p = &img[(std::size_t(y) * W + x) * 3];
        p[0] = 255; p[1] = 40; p[2] = 20;
      }
    }
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  std::fprintf(f, "P6\n%d %d\n255\n", W, H);
  const bool ok = std::fwrite(img.data(), 1, img.size(), f) == img.size();
  return std::fclose(f) == 0 && ok;
}

// Output of a shell command's first line, "" when it fails (git outside a checkout).
std::string firstLine(const std::string& command) {
  FILE* p = popen(command.c_str(), "r");
  if (!p) return "";
  char buf[256] = {0};
  const bool got = std::fgets(buf, sizeof buf, p) != nullptr;
  pclose(p);
  std::string s = got ? buf : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Short commit of the source tree this program was built from, "-dirty" when
// tracked files differ from it.
std::string sourceCommit() {
  const std::string git = std::string("git -C '") + LANDMESH_SOURCE_DIR + "' ";
  std::string c = firstLine(git + "rev-parse --short=7 HEAD 2>/dev/null");
  if (!c.empty() && !firstLine(git + "status --porcelain --untracked-files=no 2>/dev/null").empty()) c += "-dirty";
  return c;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// One results line (bench/README.md): what was measured and what came out.
nlohmann::ordered_json resultLine(const std::string& label, const std::string& commit, nlohmann::ordered_json inputs,
                          nlohmann::ordered_json figures) {
  return {{"date", utcNow()},
          {"version", LANDMESH_VERSION},
          {"commit", commit},
          {"host_cores", std::max(1u, std::thread::hardware_concurrency())},
          {"label", label},
          {"inputs", std::move(inputs)},
          {"figures", std::move(figures)}};
}

double rounded(double v, int digits) {
  const double s = std::pow(10.0, digits);
  return std::round(v * s) / s;
}

}  // namespace

int main(int argc, char** argv) {
  double ratio = 0.005, maxError = 0.5;
  int townSize = 512, repeat = 3;
  std::string data = std::filesystem::path(LANDMESH_SOURCE_DIR) / ".." / "shared" / "data";
  std::string wireframe, only, methods = "ratio,plain,meshopt,maxerror";
  int wireframeScale = 2;
  std::string runLabel, commit, json = std::filesystem::path(LANDMESH_SOURCE_DIR) / "bench" / "results" / "simplify.jsonl";
  bool record = true, commitGiven = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) { std::fprintf(stderr, "simplify_bench: %s needs a value\n", arg.c_str()); std::exit(2); }
      return argv[++a];
    };
    if (arg == "--ratio") ratio = std::stod(next());
    else if (arg == "--max-error") maxError = std::stod(next());
    else if (arg == "--town-size") townSize = std::stoi(next());
    else if (arg == "--data") data = next();
    else if (arg == "--wireframe") wireframe = next();
    else if (arg == "--wireframe-scale") wireframeScale = std::max(1, std::stoi(next()));
    else if (arg == "--repeat") repeat = std::max(1, std::stoi(next()));
    else if (arg == "--only") only = next();
    else if (arg == "--methods") methods = next();
    else if (arg == "--label") runLabel = next();
    else if (arg == "--json") json = next();
    else if (arg == "--no-record") record = false;
    else if (arg == "--commit") { commit = next(); commitGiven = true; }
    else { std::fprintf(stderr, "simplify_bench: unknown option %s\n", arg.c_str()); return 2; }
  }
  GDALAllRegister();
  std::vector<Input> inputs;
  const std::string townName = "town " + std::to_string(townSize) + "^2 0.2m";
  if (townName.find(only) != std::string::npos) inputs.push_back({townName, townTile(townSize)});
  // Each real DSM twice: with its nodata holes, and filled (no nodata, the
  // common case of a lidar DSM).
  for (const char* dir : {"ign-bresse-village", "ign-montpellier-centre"})
    for (const char* variant : {"holes", "filled"}) {
      const std::string name = std::string(dir) + (variant[0] == 'f' ? " filled" : "");
      if (name.find(only) == std::string::npos) continue;
      const std::filesystem::path d = std::filesystem::path(data) / dir;
      const std::filesystem::path dsm = d / ("dsm_050cm_" + std::string(variant) + ".tif");
      if (!std::filesystem::exists(dsm)) continue;
      Input in{name, {}};
      const std::filesystem::path ortho = d / "ortho_rgb_050cm_filled.tif";
      if (readDsm(dsm.string(), std::filesystem::exists(ortho) ? ortho.string() : "", &in.grid))
        inputs.push_back(std::move(in));
    }

  std::vector<Row> rows;
  char label[64];
  auto wanted = [&](const char* m) { return ("," + methods + ",").find("," + std::string(m) + ",") != std::string::npos; };
  for (const Input& in : inputs) {
    // Each input is a whole raster: a one-tile run, whose window border is
    // the raster's edge, where the pipeline refits the heights too.
    SimplifyOptions improved;
    improved.ratio = ratio;
    improved.refitBorderHeights = true;
    std::snprintf(label, sizeof label, "landmesh ratio %.3g", ratio);
    if (wanted("ratio"))
      rows.push_back(runOne(in, label, repeat, [&](const HeightGrid& g, TileMesh&) { return simplifyGrid(g, improved); }));
    SimplifyOptions plain = improved;
    plain.method = SimplifyMethod::kPlainHeap;
    if (wanted("plain"))
      rows.push_back(runOne(in, "plain heap QEM", repeat, [&](const HeightGrid& g, TileMesh& m) { return simplifyTile(g, std::move(m), plain); }));
    if (wanted("meshopt"))
      rows.push_back(runOne(in, "meshopt_simplify", repeat, [&](const HeightGrid&, TileMesh& m) { return meshoptSimplify(m, ratio); }));
    SimplifyOptions bounded;
    bounded.maxError = maxError;
    bounded.refitBorderHeights = true;
    std::snprintf(label, sizeof label, "landmesh max-error %.3g", maxError);
    if (wanted("maxerror"))
      rows.push_back(runOne(in, label, repeat, [&](const HeightGrid& g, TileMesh&) { return simplifyGrid(g, bounded); }));
    // --simplify-method greedy: greedy insertion alone (the bulk stage of the
    // improved method), at the same bound and budget.
    SimplifyOptions greedy = bounded;
    greedy.method = SimplifyMethod::kGreedy;
    std::snprintf(label, sizeof label, "greedy max-error %.3g", maxError);
    if (wanted("greedy"))
      rows.push_back(runOne(in, label, repeat, [&](const HeightGrid& g, TileMesh&) { return simplifyGrid(g, greedy); }));
    SimplifyOptions greedyRatio = improved;
    greedyRatio.method = SimplifyMethod::kGreedy;
    std::snprintf(label, sizeof label, "greedy ratio %.3g", ratio);
    if (wanted("greedyratio"))
      rows.push_back(runOne(in, label, repeat, [&](const HeightGrid& g, TileMesh&) { return simplifyGrid(g, greedyRatio); }));
    // --simplify-method paper: the seed paper's own step 3 on the grid mesh.
    SimplifyOptions paper = bounded;
    paper.method = SimplifyMethod::kPaper;
    std::snprintf(label, sizeof label, "paper max-error %.3g", maxError);
    if (wanted("paper"))
      rows.push_back(runOne(in, label, repeat, [&](const HeightGrid& g, TileMesh&) { return simplifyGrid(g, paper); }));
  }

  std::printf("%-24s %-24s %10s %9s %8s %8s %7s %8s %8s %10s %8s\n", "input", "method", "tris in", "tris out", "RMSE m",
              "max m", "flipped", "seconds", "cpu s", "Mpx/s/core", "peak MB");
  for (const Row& r : rows)
    std::printf("%-24s %-24s %10lld %9lld %8.3f %8.3f %7lld %8.4f %8.4f %10.2f %8.1f\n", r.input.c_str(), r.method.c_str(),
                (long long)r.trisIn, (long long)r.trisOut, r.rmse, r.maxErr, (long long)r.flipped, r.seconds,
                r.cpuSeconds, r.pixels / r.cpuSeconds / 1e6, r.peakMb);
  if (!commitGiven) commit = sourceCommit();
  std::vector<nlohmann::ordered_json> lines;
  for (const Row& r : rows)
    lines.push_back(resultLine(runLabel, commit, {{"input", r.input}, {"method", r.method}},
                               {{"pixels", r.pixels},
                                {"triangles_in", r.trisIn},
                                {"triangles_out", r.trisOut},
                                {"rmse", rounded(r.rmse, 6)},
                                {"max_error", rounded(r.maxErr, 6)},
                                {"flipped", r.flipped},
                                {"seconds", rounded(r.seconds, 6)},
                                {"cpu_seconds", rounded(r.cpuSeconds, 6)},
                                {"mpx_per_s_per_core", rounded(r.pixels / r.cpuSeconds / 1e6, 4)},
                                {"peak_rss_growth_mb", rounded(r.peakMb, 1)}}));

  // Where the time goes (landmesh rows, town tile first): per-phase CPU
  // seconds and work counters; the paper method's with --methods paper.
  for (const Input& in : inputs) {
    for (int m = 0; m < (wanted("paper") ? 3 : 2); ++m) {
      SimplifyOptions o;
      if (m == 0) o.ratio = ratio; else o.maxError = maxError;
      if (m == 2) o.method = SimplifyMethod::kPaper;
      o.refitBorderHeights = true;
      SimplifyStats st;
      simplifyGrid(in.grid, o, &st);
      char mode[64];
      if (m == 0) std::snprintf(mode, sizeof mode, "ratio %.3g", ratio);
      else std::snprintf(mode, sizeof mode, "%smax-error %.3g", m == 2 ? "paper " : "", maxError);
      lines.push_back(resultLine(runLabel, commit, {{"input", in.name}, {"counters", mode}},
                                 {{"after_predecimation", st.trianglesAfterPredecimation},
                                  {"planar_vertices", st.planarVertices},
                                  {"bucket_collapses", st.bucketCollapses},
                                  {"bucket_steps", st.bucketSteps},
                                  {"heap_collapses", st.heapCollapses},
                                  {"rejected", st.rejectedByError},
                                  {"edge_evaluations", st.edgeEvaluations},
                                  {"pixel_checks", st.pixelChecks},
                                  {"edge_flips", st.edgeFlips},
                                  {"witness_rejects", st.witnessRejects},
                                  {"placement_fallbacks", st.placementFallbacks},
                                  {"predecimate_s", rounded(st.predecimateSeconds, 4)},
                                  {"setup_s", rounded(st.setupSeconds, 4)},
                                  {"bucket_s", rounded(st.bucketSeconds, 4)},
                                  {"heap_s", rounded(st.heapSeconds, 4)},
                                  {"flip_s", rounded(st.flipSeconds, 4)}}));
    }
  }

  if (record) {
    std::ofstream f(json, std::ios::app);
    for (const nlohmann::ordered_json& line : lines) f << line.dump() << "\n";
    f.close();
    if (!f) {
      std::fprintf(stderr, "simplify_bench: cannot append to %s\n", json.c_str());
      return 1;
    }
    std::fprintf(stderr, "appended %zu lines to %s\n", lines.size(), json.c_str());
  }

  if (!wireframe.empty()) {
    SimplifyOptions bounded;
    bounded.maxError = maxError;
    bounded.refitBorderHeights = true;
    const TileMesh out = simplifyTile(inputs[0].grid, buildGridMesh(inputs[0].grid), bounded);
    if (!writeWireframe(inputs[0].grid, out, wireframe, wireframeScale)) {
      std::fprintf(stderr, "simplify_bench: cannot write %s\n", wireframe.c_str());
      return 1;
    }
    std::fprintf(stderr, "wrote %s (%zu triangles)\n", wireframe.c_str(), out.triangles.size());
  }
  return 0;
}
