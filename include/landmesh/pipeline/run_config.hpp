// Everything `landmesh run` needs, as plain values (filled by the command
// line in apps/landmesh/main.cpp, or by tests and benchmarks directly).
#pragma once

#include <cstdint>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "landmesh/core/status.hpp"
#include "landmesh/geo/georeference.hpp"
#include "landmesh/io/gltf_writer.hpp"
#include "landmesh/simplify/simplify_tile.hpp"
#include "landmesh/stitch/stitch_seam.hpp"
#include "landmesh/tiling/shard_plan.hpp"
#include "landmesh/tiling/tile_plan.hpp"

namespace landmesh {

struct OutputFormats {
  bool vrml = true;  // DIR/scene.wrl + DIR/tiles/R_C.wrl
  bool obj = true;   // DIR/tiles/R_C.obj + .mtl
  bool glb = false;  // DIR/tiles/R_C.glb
  bool tiles3d = false;  // DIR/tileset.json + coarser levels DIR/tiles/lodL/R_C.glb (implies glb)
};

// Parses a comma-separated list such as "vrml,obj". kBadInput naming
// --formats for an unknown or not yet supported entry.
Status parseFormats(const std::string& list, OutputFormats* out);
std::vector<std::string> formatNames(const OutputFormats& formats);

// Parses --glb-compression: "none", "quantize", "meshopt" or
// "quantize,meshopt". kBadInput naming the option for anything else, or for
// meshopt when this build has no meshoptimizer.
Status parseGlbCompression(const std::string& list, GlbOptions* out);
std::string glbCompressionName(const GlbOptions& options);

// Parses --simplify-method: "qem" (SimplifyMethod::kImproved, the paper's
// improved quadric error metric), "greedy" (SimplifyMethod::kGreedy) or
// "paper" (SimplifyMethod::kPaper). kBadInput naming the option for
// anything else.
Status parseSimplifyMethod(const std::string& name, SimplifyMethod* out);
std::string simplifyMethodName(SimplifyMethod method);

struct RunConfig {
  std::string dsmPath;
  std::string orthoPath;  // empty: untextured, colour plays no part
  std::string outDir;
  TilingParams tiling;
  bool simplify = true;  // false: keep the full grid mesh
  // --fill-holes: nodata holes at most this many sampled pixels across (their
  // bounding box) are filled before meshing (fill/fill_small_holes.hpp); 0: off.
  // 0 .. Cs.
  int fillHoles = 0;
  SimplifyOptions simplifyOptions;
  StitchOptions stitchOptions;
  OutputFormats formats;
  GlbOptions glb;           // KHR_mesh_quantization / EXT_meshopt_compression of every .glb (all levels)
  GeoOptions geo;           // --crs, --vertical-crs (3D Tiles placement; --crs also names the CRS in the report)
  int threads = 0;          // 0: all cores
  int jpegQuality = 85;     // 1..100
  int denseTiles = 0;       // tiles in the dense stages at once; 0: 2 x threads
  int parkMb = 8;           // MB of packed tiles held in memory while they wait; more goes to temporary files
  bool force = false;       // write into a non-empty folder that is not a landmesh run
  bool resume = false;      // skip the tiles a previous run of the same inputs and options finished
  // Bring the finished run in outDir up to date with changed inputs: only
  // the tiles whose inputs changed, the neighbours whose seams they touch
  // (and 3D Tiles parents above them) are computed, only changed files are
  // written (update_plan.hpp). Excludes resume, force and shard.
  bool update = false;
  bool quiet = false;
  // Set: compute and write only this shard of the run into outDir, shared
  // with the other shards (shard_scope.hpp); `landmesh finish` completes it.
  std::optional<ShardSpec> shard;
  std::string commandLine;  // for the report
  // Called after each leaf tile this run computed has left the graph
  // (written or failed), with the number of such tiles so far, from one
  // thread at a time.
  // The place for the application's process-wide decisions (e.g. handing
  // freed memory back to the system); the library makes none. Must not
  // throw; it cannot change any output.
  std::function<void(int64_t tilesDone)> afterTile;
  // When not null and set non-zero (by the application's signal handler),
  // the run takes no new tile: the tiles in flight are finished or dropped
  // (files are atomic, the manifest lists only finished tiles), no scene
  // file or report.json is written, and runLandmesh returns ok with
  // RunOutcome::interrupted; --resume completes the folder.
  const std::atomic<int>* stop = nullptr;
};

}  // namespace landmesh
