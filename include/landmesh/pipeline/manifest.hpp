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

class Manifest {
 public:
  Manifest() = default;
  ~Manifest();
  Manifest(const Manifest&) = delete;
  Manifest& operator=(const Manifest&) = delete;

  // Starts a fresh manifest for `fingerprint` in dir/.landmesh.
  Status create(const std::filesystem::path& dir, const nlohmann::json& fingerprint);
  // Opens an existing one for --resume: kBadInput naming --resume when it was
  // made with other inputs or options; fills `finished` (tile index -> record)
  // with the tiles whose every file exists with its recorded checksum.
  Status resume(const std::filesystem::path& dir, const nlohmann::json& fingerprint, const TilePlan& plan,
                std::map<int64_t, TileResult>* finished);
  // Appends a finished tile (thread safe; flushed before returning).
  Status append(const TileResult& r);

 private:
  Status openForAppend();
  std::filesystem::path dir_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
};

}  // namespace landmesh
