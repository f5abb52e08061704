// Totals of a run and the report.json that describes it (docs/contracts.md's
// contract: version, inputs, options, plan, origin, tiles, triangles,
// seconds per stage, peak memory, measured error).
#pragma once

#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "landmesh/pipeline/tile_work.hpp"
#include "landmesh/tiling/raster_source.hpp"

namespace landmesh {

struct RunContext;

// Collects per-tile results; safe to call from several graph nodes.
class RunTotals {
 public:
  explicit RunTotals(const TilePlan& plan) : plan_(plan), results_(static_cast<std::size_t>(plan.tileCount())) {}
  void add(const TileResult& r);
  void noteWaiting(std::size_t waiting, std::size_t heldBytes);
  void noteSpilled();
  void fatal(const Status& s);

  int64_t done() const;
  int64_t failed() const;  // of done()
  bool present(int64_t index) const;  // a result was added for tile `index`
  Status fatalStatus() const;
  // kRuntime naming the failed tiles, ok when none failed.
  Status failureStatus() const;
  double zmin() const;
  double zmax() const;
  std::vector<std::string> writtenTileNames() const;
  // The per-tile list, and the run's aggregates into `report`.
  nlohmann::json tilesJson(nlohmann::json* report) const;
  std::size_t maxWaiting() const;
  // Every tile's result (by tile index; default-constructed when absent).
  std::vector<TileResult> results() const;

 private:
  mutable std::mutex mutex_;
  TilePlan plan_;
  std::vector<TileResult> results_;
  std::vector<bool> present_ = std::vector<bool>(results_.size(), false);
  int64_t done_ = 0;
  std::size_t maxWaiting_ = 0;
  std::size_t maxHeldBytes_ = 0;
  int64_t spilled_ = 0;
  Status fatal_;
};

nlohmann::json planToJson(const TilePlan& plan);
nlohmann::json inputToJson(const RasterInfo& info);
nlohmann::json buildReport(const RunContext& ctx, const RunTotals& totals, int threads, std::size_t tokens,
                           double seconds);
std::string summaryLine(const RunContext& ctx, const RunTotals& totals, double seconds);
// What must match for --resume to reuse a previous run's tiles: the
// version, the inputs (absolute path, size and modification time of each
// file) and every option that changes output bytes.
nlohmann::json runFingerprint(const RunContext& ctx);

// Peak resident memory of this process (VmHWM), MB.
double peakRssMb();

}  // namespace landmesh
