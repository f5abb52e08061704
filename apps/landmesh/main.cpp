// landmesh command line: arguments -> config -> run -> exit status.
//   0 done; 2 bad usage or bad input (one line on stderr naming the file or
//   option); 1 a failure while running (the tile is named).
#include <cpl_error.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "landmesh/eval/run_evaluator.hpp"
#include "landmesh/pipeline/progress.hpp"
#include "landmesh/pipeline/run_landmesh.hpp"
#include "landmesh/synth/town_generator.hpp"

namespace {

int report(const landmesh::Status& s) {
  if (!s.isOk()) std::fprintf(stderr, "landmesh: %s\n", s.message().c_str());
  return s.exitCode();
}

void addTilingOptions(CLI::App* cmd, landmesh::TilingParams* t) {
  cmd->add_option("--tile-size", t->tileSize, "Tile size C, original pixels (core of each tile)")
      ->capture_default_str();
  cmd->add_option("--overlap", t->overlap, "Overlap mu between neighbour windows, sampled pixels (0 .. Cs/2)")
      ->capture_default_str();
  cmd->add_option("--sampling", t->sampling, "Sampling rate s: one vertex per s x s original pixels")
      ->capture_default_str();
}

std::string joinArgs(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CPLSetErrorHandler(CPLQuietErrorHandler);  // GDAL errors come back as Status messages
  std::signal(SIGXFSZ, SIG_IGN);             // a file size limit fails the write (EFBIG), named, exit 1
  CLI::App app{"landmesh " LANDMESH_VERSION
               ": streams a DSM (+ orthophoto) of any size into simplified, textured, seamless mesh tiles"};
  app.set_version_flag("--version", "landmesh " LANDMESH_VERSION);
  app.require_subcommand(1);

  landmesh::RunConfig run;
  std::string formats = "vrml,obj";
  std::string glbCompression = "none";
  double maxError = run.simplifyOptions.maxError;
  double ratio = 0;
  bool noSimplify = false;
  std::string simplifyMethod = "qem";
  CLI::App* runCmd = app.add_subcommand("run", "Mesh a DSM (+ orthophoto) into tiles under --out");
  runCmd->add_option("--dsm", run.dsmPath, "DSM raster (one band of heights, metres; any GDAL format)")
      ->required();
  runCmd->add_option("--ortho", run.orthoPath,
                     "RGB orthophoto in the DSM's CRS (any grid); without it tiles are untextured");
  runCmd->add_option("--out", run.outDir, "Output folder (created; must be empty or a previous landmesh run)")
      ->required();
  addTilingOptions(runCmd, &run.tiling);
  auto* maxErrorOpt = runCmd->add_option("--max-error", maxError,
                                         "Simplify until the vertical error would exceed METRES (bounds the "
                                         "height difference at every valid sampled pixel centre)")
                          ->capture_default_str();
  auto* ratioOpt =
      runCmd->add_option("--ratio", ratio, "Instead of --max-error: keep this FRACTION of the grid's triangles (0..1]");
  maxErrorOpt->excludes(ratioOpt);
  runCmd->add_flag("--no-simplify", noSimplify, "Keep the full grid mesh (two triangles per sampled pixel)");
  runCmd->add_option("--simplify-method", simplifyMethod,
                     "qem: the paper's improved quadric error metric; greedy: greedy insertion alone (the same "
                     "--max-error bound, several times faster, several times the triangles)")
      ->capture_default_str();
  runCmd->add_option("--color-weight", run.simplifyOptions.colorWeight,
                     "Weight of orthophoto colour in the simplification error (0 = geometry only)")
      ->capture_default_str();
  runCmd->add_option("--stitch-epsilon", run.stitchOptions.epsilon,
                     "Seam stitch-to-point distance, metres (closer points are merged, others split an edge)")
      ->capture_default_str();
  runCmd->add_option("--glb-compression", glbCompression,
                     "Compression of the .glb tiles: none, quantize (KHR_mesh_quantization), meshopt "
                     "(EXT_meshopt_compression) or quantize,meshopt")
      ->capture_default_str();
  runCmd->add_option("--formats", formats, "Comma-separated outputs: vrml, obj, glb, 3dtiles (glb + tileset.json with levels of detail)")->capture_default_str();
  runCmd->add_option("--threads", run.threads, "Worker threads (0 = all cores); output is identical for any value")
      ->capture_default_str();
  runCmd->add_option("--dense-tiles", run.denseTiles,
                     "Tiles in the dense stages at once (0 = 2 x threads); bounds memory")
      ->capture_default_str();
  runCmd->add_option("--park-mb", run.parkMb,
                     "MB of compressed tiles kept in memory while they wait for neighbours; more spill to DIR/.landmesh")
      ->capture_default_str();
  runCmd->add_option("--jpeg-quality", run.jpegQuality, "JPEG quality of the texture tiles (1..100)")
      ->capture_default_str();
  runCmd->add_flag("--resume", run.resume,
                   "Skip the tiles a previous run into --out finished (same inputs and options); same bytes as an "
                   "uninterrupted run");
  runCmd->add_flag("--force", run.force, "Write into a non-empty folder that is not a previous landmesh run");
  runCmd->add_flag("--quiet", run.quiet, "No progress output (errors and the summary line only)");

  std::string planDsm;
  landmesh::TilingParams planTiling;
  CLI::App* planCmd = app.add_subcommand("plan", "Print the tiling plan (equation 1) as JSON");
  planCmd->add_option("--dsm", planDsm, "DSM raster")->required();
  addTilingOptions(planCmd, &planTiling);

  landmesh::TownOptions town;
  std::string synthOut;
  CLI::App* synthCmd = app.add_subcommand("synth", "Write a deterministic synthetic town DSM + orthophoto");
  synthCmd->add_option("--out", synthOut, "Output folder (writes dsm.tif and ortho.tif)")->required();
  synthCmd->add_option("--width", town.width, "Columns, pixels")->capture_default_str();
  synthCmd->add_option("--height", town.height, "Rows, pixels")->capture_default_str();
  synthCmd->add_option("--pixel-size", town.pixelSize, "Pixel size, metres")->capture_default_str();
  synthCmd->add_option("--seed", town.seed, "Scene variation")->capture_default_str();
  synthCmd->add_option("--holes", town.holeFraction, "Fraction of pixels that are nodata holes (0..0.5)")
      ->capture_default_str();

  landmesh::EvalOptions eval;
  CLI::App* checkCmd = app.add_subcommand("check", "Check a run's OBJ tiles: cracks, flips, coverage, error");
  checkCmd->add_option("--out", eval.outDir, "Output folder of a run (with --formats obj)")->required();
  checkCmd->add_option("--dsm", eval.dsmPath, "The run's DSM")->required();
  checkCmd->add_option("--ortho", eval.orthoPath, "The run's orthophoto (measures texture error)");

  const std::string first = argc > 1 ? argv[1] : "";
  if (!first.empty() && first[0] != '-' && first != "run" && first != "plan" && first != "synth" && first != "check") {
    std::fprintf(stderr, "landmesh: unknown command '%s' (expected run, plan, synth or check; see landmesh --help)\n",
                 argv[1]);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    std::fprintf(stderr, "landmesh: %s (see landmesh --help)\n", what.c_str());
    return 2;
  }

  if (runCmd->parsed()) {
    landmesh::Status s = landmesh::parseFormats(formats, &run.formats);
    if (!s.isOk()) return report(s);
    s = landmesh::parseGlbCompression(glbCompression, &run.glb);
    if (!s.isOk()) return report(s);
    s = landmesh::parseSimplifyMethod(simplifyMethod, &run.simplifyOptions.method);
    if (!s.isOk()) return report(s);
    if (*ratioOpt) {
      if (!(ratio > 0.0 && ratio <= 1.0)) return report(landmesh::Status::badInput("--ratio must be in (0, 1]"));
      run.simplifyOptions.ratio = ratio;
    }
    if (!(maxError >= 0.0)) return report(landmesh::Status::badInput("--max-error must be >= 0 metres"));
    run.simplifyOptions.maxError = maxError;
    run.simplify = !noSimplify;
    if (run.jpegQuality < 1 || run.jpegQuality > 100)
      return report(landmesh::Status::badInput("--jpeg-quality must be in 1..100"));
    if (run.threads < 0) return report(landmesh::Status::badInput("--threads must be >= 0"));
    if (run.parkMb < 0) return report(landmesh::Status::badInput("--park-mb must be >= 0"));
    if (run.denseTiles < 0) return report(landmesh::Status::badInput("--dense-tiles must be >= 0"));
    if (run.simplifyOptions.colorWeight < 0) return report(landmesh::Status::badInput("--color-weight must be >= 0"));
    if (!(run.stitchOptions.epsilon >= 0)) return report(landmesh::Status::badInput("--stitch-epsilon must be >= 0"));
    run.commandLine = joinArgs(argc, argv);
    landmesh::RunOutcome outcome;
    s = landmesh::runLandmesh(run, &outcome);
    if (!outcome.summary.empty()) {
      char ts[32];
      std::fprintf(stderr, "%s landmesh: %s -> %s\n", landmesh::timestampNow(ts), outcome.summary.c_str(),
                   run.outDir.c_str());
    }
    return report(s);
  }
  if (planCmd->parsed()) {
    nlohmann::json plan;
    landmesh::Status s = landmesh::planJson(planDsm, planTiling, &plan);
    if (!s.isOk()) return report(s);
    std::cout << plan.dump(2) << "\n";
    return 0;
  }
  if (synthCmd->parsed()) {
    std::error_code ec;
    std::filesystem::create_directories(synthOut, ec);
    if (ec) return report(landmesh::Status::badInput("--out " + synthOut + ": cannot create folder: " + ec.message()));
    landmesh::Status s = landmesh::writeTownGeoTiffs(town, synthOut + "/dsm.tif", synthOut + "/ortho.tif");
    if (s.isOk()) std::fprintf(stderr, "landmesh: wrote %s/dsm.tif and %s/ortho.tif\n", synthOut.c_str(), synthOut.c_str());
    return report(s);
  }
  if (checkCmd->parsed()) {
    landmesh::EvalReport r;
    landmesh::Status s = landmesh::evaluateRun(eval, &r);
    if (!s.isOk()) return report(s);
    std::cout << r.toJson().dump() << "\n";
    return 0;
  }
  return 2;
}
