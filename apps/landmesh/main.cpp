// landmesh command line: arguments -> config -> run -> exit status.
//   0 done; 2 bad usage or bad input (one line on stderr naming the file or
//   option, before any work); 1 a failure while running (the tile is named).
// One function adds each subcommand's options, one runs it. Option values
// are checked by CLI11 validators while parsing (CLI11 words such a line
// "--option: what is wrong"); what needs the inputs (rasters, the tiling
// plan) is checked by the library before any work.
#include <cpl_error.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "keep_tile_buffers.hpp"
#include "stop_on_signal.hpp"
#include "landmesh/eval/run_evaluator.hpp"
#include "landmesh/pipeline/finish_run.hpp"
#include "landmesh/pipeline/progress.hpp"
#include "landmesh/pipeline/run_landmesh.hpp"
#include "landmesh/synth/town_generator.hpp"

namespace landmesh {
namespace {

int report(const Status& s) {
  if (!s.isOk()) std::fprintf(stderr, "landmesh: %s\n", s.message().c_str());
  return s.exitCode();
}

std::string joinArgs(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

// --- Validators. They see the option's text before conversion; text that
// is not a number passes here and fails CLI11's conversion instead.

// A number `test` accepts; otherwise the line says "must be `rule`".
CLI::Validator numberWhere(bool (*test)(double), const std::string& rule) {
  return CLI::Validator(
      [test, rule](std::string& text) {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v)) return std::string();
        return test(v) ? std::string() : "must be " + rule;
      },
      "", "");
}
CLI::Validator atLeastZero(const std::string& unit = "") {
  return numberWhere([](double v) { return v >= 0.0; }, unit.empty() ? ">= 0" : ">= 0 " + unit);
}
const CLI::Validator kFraction = numberWhere([](double v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
const CLI::Validator kJpegQuality = numberWhere([](double v) { return v >= 1.0 && v <= 100.0; }, "in 1..100");

// One of the library's parsers as a validator. Their messages start with
// the option's name, which CLI11 puts in front itself.
template <class T>
CLI::Validator parsedBy(Status (*parse)(const std::string&, T*)) {
  return CLI::Validator(
      [parse](std::string& text) {
        T value{};
        const Status s = parse(text, &value);
        if (s.isOk()) return std::string();
        const std::string& m = s.message();
        const std::size_t named = m.rfind("--", 0) == 0 ? m.find(": ") : std::string::npos;
        return named == std::string::npos ? m : m.substr(named + 2);
      },
      "", "");
}

void addTilingOptions(CLI::App* cmd, TilingParams* t) {
  cmd->add_option("--tile-size", t->tileSize, "Tile size C, original pixels (core of each tile)")
      ->capture_default_str();
  cmd->add_option("--overlap", t->overlap, "Overlap mu between neighbour windows, sampled pixels (0 .. Cs/2)")
      ->capture_default_str();
  cmd->add_option("--sampling", t->sampling, "Sampling rate s: one vertex per s x s original pixels")
      ->capture_default_str();
}

// --- landmesh run

struct RunArgs {
  RunConfig config;
  std::string formats = "vrml,obj";
  std::string glbCompression = "none";
  std::string simplifyMethod = "qem";
  double maxError = RunConfig{}.simplifyOptions.maxError;
  double ratio = 0;
  bool noSimplify = false;
  std::string shard;  // --shard K/N or auto/N; empty: a one-machine run
  CLI::Option* ratioOption = nullptr;
};

CLI::App* addRunCommand(CLI::App& app, RunArgs* a) {
  RunConfig& run = a->config;
  CLI::App* cmd = app.add_subcommand("run", "Mesh a DSM (+ orthophoto) into tiles under --out");
  cmd->add_option("--dsm", run.dsmPath, "DSM raster (one band of heights, metres; any GDAL format)")->required();
  cmd->add_option("--ortho", run.orthoPath,
                  "RGB orthophoto in the DSM's CRS (any grid); without it tiles are untextured");
  cmd->add_option("--out", run.outDir, "Output folder (created; must be empty or a previous landmesh run)")
      ->required();
  addTilingOptions(cmd, &run.tiling);
  CLI::Option* maxError = cmd->add_option("--max-error", a->maxError,
                                          "Simplify until the vertical error would exceed METRES (bounds the "
                                          "height difference at every valid sampled pixel centre)")
                              ->capture_default_str()
                              ->check(atLeastZero("metres"));
  a->ratioOption =
      cmd->add_option("--ratio", a->ratio, "Instead of --max-error: keep this FRACTION of the grid's triangles (0..1]")
          ->check(kFraction);
  maxError->excludes(a->ratioOption);
  cmd->add_flag("--no-simplify", a->noSimplify, "Keep the full grid mesh (two triangles per sampled pixel)");
  cmd->add_option("--fill-holes", run.fillHoles,
                  "Fill nodata holes up to PX sampled pixels across (their bounding box) before meshing; larger "
                  "holes stay open (0 = off, at most a tile)")
      ->capture_default_str()
      ->check(atLeastZero("sampled pixels"));
  cmd->add_option("--simplify-method", a->simplifyMethod,
                  "qem: the paper's improved quadric error metric; greedy: greedy insertion alone (the same "
                  "--max-error bound, several times faster, several times the triangles); paper: the paper's own "
                  "simplifier on the grid mesh (planar regions through a bucket queue, the rest through the heap; "
                  "many times slower, to compare with)")
      ->capture_default_str()
      ->check(parsedBy(parseSimplifyMethod));
  cmd->add_option("--color-weight", run.simplifyOptions.colorWeight,
                  "Weight of orthophoto colour in the simplification error (0 = geometry only)")
      ->capture_default_str()
      ->check(atLeastZero());
  cmd->add_option("--stitch-epsilon", run.stitchOptions.epsilon,
                  "Seam stitch-to-point distance, metres (closer points are merged, others split an edge)")
      ->capture_default_str()
      ->check(atLeastZero());
  cmd->add_option("--glb-compression", a->glbCompression,
                  "Compression of the .glb tiles: none, quantize (KHR_mesh_quantization), meshopt "
                  "(EXT_meshopt_compression) or quantize,meshopt")
      ->capture_default_str()
      ->check(parsedBy(parseGlbCompression));
  cmd->add_option("--formats", a->formats,
                  "Comma-separated outputs: vrml, obj, glb, 3dtiles (glb + tileset.json with levels of detail)")
      ->capture_default_str()
      ->check(parsedBy(parseFormats));
  cmd->add_option("--threads", run.threads, "Worker threads (0 = all cores); output is identical for any value")
      ->capture_default_str()
      ->check(atLeastZero());
  cmd->add_option("--dense-tiles", run.denseTiles, "Tiles in the dense stages at once (0 = 2 x threads); bounds memory")
      ->capture_default_str()
      ->check(atLeastZero());
  cmd->add_option("--park-mb", run.parkMb,
                  "MB of compressed tiles kept in memory while they wait for neighbours; more spill to DIR/.landmesh")
      ->capture_default_str()
      ->check(atLeastZero());
  cmd->add_option("--jpeg-quality", run.jpegQuality, "JPEG quality of the texture tiles (1..100)")
      ->capture_default_str()
      ->check(kJpegQuality);
  cmd->add_option("--crs", run.geo.crs,
                  "The DSM's CRS (e.g. EPSG:2154, or EPSG:2154+5720 with its heights' datum), replacing the one "
                  "its file names, or giving one to a file that names none; 3D Tiles need one");
  cmd->add_option("--vertical-crs", run.geo.verticalCrs,
                  "3D Tiles: the heights' vertical CRS (e.g. EPSG:5773 EGM96, EPSG:5720 NGF-IGN69, EPSG:5709 NAP), "
                  "converted to ellipsoidal heights through PROJ's geoid grid, or 'ellipsoidal'; default: the "
                  "DSM CRS's vertical part, else ellipsoidal");
  CLI::Option* resume = cmd->add_flag("--resume", run.resume,
                                      "Skip the tiles a previous run into --out finished (same inputs and options); "
                                      "same bytes as an uninterrupted run");
  CLI::Option* shard = cmd->add_option("--shard", a->shard,
                                       "K/N: compute only shard K of N (0 <= K < N) into the shared --out, then "
                                       "landmesh finish; auto/N takes K from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX");
  CLI::Option* force =
      cmd->add_flag("--force", run.force, "Write into a non-empty folder that is not a previous landmesh run");
  cmd->add_flag("--update", run.update,
                "Bring the finished run in --out up to date with changed inputs: recompute only the tiles whose "
                "DSM or orthophoto window changed, their seam neighbours and 3D Tiles parents; rewrite only "
                "changed files (same bytes as a fresh run)")
      ->excludes(resume)
      ->excludes(shard)
      ->excludes(force);
  cmd->add_flag("--quiet", run.quiet, "No progress output (errors and the summary line only)");
  return cmd;
}

int runCommand(RunArgs& a, const std::string& commandLine) {
  RunConfig& run = a.config;
  run.stop = app::stopOnTerminationSignals();
  // (The validators accepted these strings, so the parsers succeed.)
  if (const Status s = parseFormats(a.formats, &run.formats); !s.isOk()) return report(s);
  if (const Status s = parseGlbCompression(a.glbCompression, &run.glb); !s.isOk()) return report(s);
  if (const Status s = parseSimplifyMethod(a.simplifyMethod, &run.simplifyOptions.method); !s.isOk()) return report(s);
  if (*a.ratioOption) run.simplifyOptions.ratio = a.ratio;
  run.simplifyOptions.maxError = a.maxError;
  run.simplify = !a.noSimplify;
  if (!a.shard.empty()) {
    ShardSpec spec;
    if (const Status s = parseShardSpec(a.shard, ShardEnvironment::fromProcess(), &spec); !s.isOk()) return report(s);
    run.shard = spec;
  }
  run.commandLine = commandLine;
  app::keepTileBuffersInProcess();
  run.afterTile = app::trimFreedMemoryEvery(app::kTrimEveryTiles);
  RunOutcome outcome;
  const Status s = runLandmesh(run, &outcome);
  if (s.isOk() && outcome.interrupted) {
    char ts[32];
    const int signal = run.stop->load();
    // An interrupted --update is completed by the same --update again.
    std::fprintf(stderr, "%s landmesh: interrupted by %s: %lld of %lld tiles %s in %s; %s completes it\n",
                 timestampNow(ts), app::signalName(signal), static_cast<long long>(outcome.tilesDone),
                 static_cast<long long>(outcome.tilesTotal), run.update ? "up to date" : "finished", run.outDir.c_str(),
                 run.update ? "--update" : "--resume");
    return 128 + signal;
  }
  if (!outcome.summary.empty()) {
    char ts[32];
    std::fprintf(stderr, "%s landmesh: %s -> %s\n", timestampNow(ts), outcome.summary.c_str(), run.outDir.c_str());
  }
  return report(s);
}

// --- landmesh finish

CLI::App* addFinishCommand(CLI::App& app, FinishConfig* f) {
  CLI::App* cmd = app.add_subcommand(
      "finish", "After every shard of a sharded run (run --shard K/N): the levels above the shards, scene files, report");
  cmd->add_option("--out", f->outDir, "The sharded run's output folder")->required();
  cmd->add_option("--threads", f->threads, "Worker threads (0 = all cores); output is identical for any value")
      ->capture_default_str()
      ->check(atLeastZero());
  cmd->add_flag("--quiet", f->quiet, "No progress output (errors and the summary line only)");
  return cmd;
}

int finishCommand(FinishConfig& f, const std::string& commandLine) {
  f.commandLine = commandLine;
  RunOutcome outcome;
  const Status s = finishShardedRun(f, &outcome);
  if (!outcome.summary.empty()) {
    char ts[32];
    std::fprintf(stderr, "%s landmesh: %s -> %s\n", timestampNow(ts), outcome.summary.c_str(), f.outDir.c_str());
  }
  return report(s);
}

// --- landmesh plan

struct PlanArgs {
  std::string dsm;
  TilingParams tiling;
  int shards = 0;
  std::string formats = "vrml,obj";
};

CLI::App* addPlanCommand(CLI::App& app, PlanArgs* a) {
  CLI::App* cmd = app.add_subcommand("plan", "Print the tiling plan (equation 1) as JSON");
  cmd->add_option("--dsm", a->dsm, "DSM raster")->required();
  addTilingOptions(cmd, &a->tiling);
  cmd->add_option("--shards", a->shards, "Also print how a run of N shards (run --shard K/N) splits the tiles")
      ->check(CLI::Range(1, kMaxShards));
  cmd->add_option("--formats", a->formats, "The run's --formats (with 3dtiles the split weighs the levels of detail)")
      ->capture_default_str()
      ->check(parsedBy(parseFormats));
  return cmd;
}

int planCommand(const PlanArgs& a) {
  nlohmann::json plan;
  OutputFormats formats;
  if (const Status s = parseFormats(a.formats, &formats); !s.isOk()) return report(s);
  if (const Status s = planJson(a.dsm, a.tiling, a.shards, formats.tiles3d, &plan); !s.isOk()) return report(s);
  std::cout << plan.dump(2) << "\n";
  return 0;
}

// --- landmesh synth

struct SynthArgs {
  TownOptions town;
  std::string out;
};

CLI::App* addSynthCommand(CLI::App& app, SynthArgs* a) {
  CLI::App* cmd = app.add_subcommand("synth", "Write a deterministic synthetic town DSM + orthophoto");
  cmd->add_option("--out", a->out, "Output folder (writes dsm.tif and ortho.tif)")->required();
  cmd->add_option("--width", a->town.width, "Columns, pixels")->capture_default_str();
  cmd->add_option("--height", a->town.height, "Rows, pixels")->capture_default_str();
  cmd->add_option("--pixel-size", a->town.pixelSize, "Pixel size, metres")->capture_default_str();
  cmd->add_option("--seed", a->town.seed, "Scene variation")->capture_default_str();
  cmd->add_option("--holes", a->town.holeFraction, "Fraction of pixels that are nodata holes (0..0.5)")
      ->capture_default_str();
  return cmd;
}

int synthCommand(const SynthArgs& a) {
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) return report(Status::badInput("--out " + a.out + ": cannot create folder: " + ec.message()));
  const Status s = writeTownGeoTiffs(a.town, a.out + "/dsm.tif", a.out + "/ortho.tif");
  if (s.isOk()) std::fprintf(stderr, "landmesh: wrote %s/dsm.tif and %s/ortho.tif\n", a.out.c_str(), a.out.c_str());
  return report(s);
}

// --- landmesh check

CLI::App* addCheckCommand(CLI::App& app, EvalOptions* eval) {
  CLI::App* cmd = app.add_subcommand("check", "Check a run's OBJ tiles: cracks, flips, coverage, error");
  cmd->add_option("--out", eval->outDir, "Output folder of a run (with --formats obj)")->required();
  cmd->add_option("--dsm", eval->dsmPath, "The run's DSM")->required();
  cmd->add_option("--ortho", eval->orthoPath, "The run's orthophoto (measures texture error)");
  return cmd;
}

int checkCommand(const EvalOptions& eval) {
  EvalReport r;
  if (const Status s = evaluateRun(eval, &r); !s.isOk()) return report(s);
  std::cout << r.toJson().dump() << "\n";
  return 0;
}

}  // namespace
}  // namespace landmesh

int main(int argc, char** argv) {
  using namespace landmesh;
  CPLSetErrorHandler(CPLQuietErrorHandler);  // GDAL errors come back as Status messages
  std::signal(SIGXFSZ, SIG_IGN);             // a file size limit fails the write (EFBIG), named, exit 1
  CLI::App app{"landmesh " LANDMESH_VERSION
               ": streams a DSM (+ orthophoto) of any size into simplified, textured, seamless mesh tiles"};
  app.set_version_flag("--version", "landmesh " LANDMESH_VERSION);
  app.require_subcommand(0, 1);  // an unknown word is then named by CLI11 ("not expected")
  RunArgs runArgs;
  PlanArgs planArgs;
  SynthArgs synthArgs;
  EvalOptions checkArgs;
  FinishConfig finishArgs;
  CLI::App* run = addRunCommand(app, &runArgs);
  CLI::App* finish = addFinishCommand(app, &finishArgs);
  CLI::App* plan = addPlanCommand(app, &planArgs);
  CLI::App* synth = addSynthCommand(app, &synthArgs);
  CLI::App* check = addCheckCommand(app, &checkArgs);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ValidationError& e) {
    std::fprintf(stderr, "landmesh: %s\n", e.what());
    return 2;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "landmesh: %s (see landmesh --help)\n", e.what());
    return 2;
  }
  if (run->parsed()) return runCommand(runArgs, joinArgs(argc, argv));
  if (finish->parsed()) return finishCommand(finishArgs, joinArgs(argc, argv));
  if (plan->parsed()) return planCommand(planArgs);
  if (synth->parsed()) return synthCommand(synthArgs);
  if (check->parsed()) return checkCommand(checkArgs);
  std::fprintf(stderr, "landmesh: a command is required: run, finish, plan, synth or check (see landmesh --help)\n");
  return 2;
}
