// The run's manifest (DIR/.landmesh/): which tiles are finished, with a
// checksum of each of their files, so that `--resume` skips them and the
// resumed output is byte-identical to an uninterrupted run.
//
//   DIR/.landmesh/run.json        the fingerprint of inputs and options
//   DIR/.landmesh/manifest.jsonl  one line per finished tile, appended after
//                                 its files were renamed into place
// A line cut short by a crash is ignored (its tile is simply redone).
#pragma once

#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "landmesh/core/status.hpp"
#include "landmesh/pipeline/tile_work.hpp"

namespace landmesh {

// What the manifest keeps of a finished tile (enough for report.json).
nlohmann::json tileRecord(const TileResult& r);
// Inverse of tileRecord; false when the record is malformed.
bool parseTileRecord(const nlohmann::json& j, TileResult* r);

// Where a manifest lives: its folder (run.json, manifest.jsonl), the folder
// its tiles' file names are relative to, and the temporary files' folder.
struct ManifestLocation {
  std::filesystem::path folder, tilesDir, tmpDir;
  std::string label;  // what messages call it (the output folder, or a shard of it)
  // A one-machine run's: DIR/.landmesh, DIR/tiles, DIR/.landmesh/tmp.
  static ManifestLocation ofRun(const std::filesystem::path& outDir);
};

class Manifest {
 public:
  Manifest() = default;
  ~Manifest();
  Manifest(const Manifest&) = delete;
  Manifest& operator=(const Manifest&) = delete;

  // Starts a fresh manifest for `fingerprint` in dir/.landmesh.
  Status create(const std::filesystem::path& dir, const nlohmann::json& fingerprint);
  Status create(const ManifestLocation& where, const nlohmann::json& fingerprint);
  // Opens an existing one for --resume: kBadInput naming --resume when it was
  // made with other inputs or options; fills `finished` (tile index -> record)
  // with the tiles whose every file exists with its recorded checksum.
  Status resume(const std::filesystem::path& dir, const nlohmann::json& fingerprint, const TilePlan& plan,
                std::map<int64_t, TileResult>* finished);
  Status resume(const ManifestLocation& where, const nlohmann::json& fingerprint, const TilePlan& plan,
                std::map<int64_t, TileResult>* finished);
  // Opens an existing one for --update, whatever inputs its run.json names
  // (the caller compared the options and the grids): fills `records` with
  // the tiles whose every file exists with its recorded checksum, rewrites
  // the manifest with them and opens it for appending. A tile's last line
  // is its record.
  Status openForUpdate(const ManifestLocation& where, const TilePlan& plan, std::map<int64_t, TileResult>* records);
  // Appends a finished tile (thread safe; flushed before returning).
  Status append(const TileResult& r);

  // The tiles the manifest at `where` lists (tile index -> record), without
  // reading their files: for `landmesh finish`, which trusts the manifests
  // of shards that completed. Lines cut short and keys outside `plan` are
  // skipped. kRuntime naming the manifest when it cannot be read.
  static Status readRecords(const ManifestLocation& where, const TilePlan& plan,
                            std::map<int64_t, TileResult>* records);

 private:
  Status openForAppend();
  Status reopenVerified(const TilePlan& plan, std::map<int64_t, TileResult>* finished);
  std::filesystem::path manifestPath() const { return where_.folder / "manifest.jsonl"; }
  ManifestLocation where_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
};

}  // namespace landmesh
