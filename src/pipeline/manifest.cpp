#include "landmesh/pipeline/manifest.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

#include <unistd.h>

#include "landmesh/io/atomic_file.hpp"

namespace landmesh {
namespace fs = std::filesystem;

namespace {

nlohmann::json vec(const Vec3& v) { return {v.x, v.y, v.z}; }
Vec3 vec(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
// 64-bit hashes as decimal strings (JSON readers need not hold 64-bit integers).
nlohmann::json hashList(const std::array<uint64_t, 4>& h) {
  return {std::to_string(h[0]), std::to_string(h[1]), std::to_string(h[2]), std::to_string(h[3])};
}

}  // namespace

nlohmann::json tileRecord(const TileResult& r) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [name, sum] : r.files) files[name] = std::to_string(sum);
  nlohmann::json record = {{"row", r.key.row},
          {"col", r.key.col},
          {"triangles_in", r.trianglesIn},
          {"triangles_out", r.trianglesOut},
          {"rmse", r.error.rmse},
          {"max_error", r.error.max},
          {"samples", r.error.samples},
          {"zmin", r.zmin},
          {"zmax", r.zmax},
          {"filled_pixels", r.filledPixels},
          {"open_pixels", r.openPixels},
          {"inputs", std::to_string(r.inputHash)},
          {"sides", hashList(r.sideHashes)},
          {"stitched", hashList(r.stitchedWith)},
          {"piece", std::to_string(r.pieceHash)},
          {"children", hashList(r.childPieces)},
          {"files", files}};
  // 3D Tiles: where the glb sits, so that a resumed run's tileset.json
  // needs no finished tile's mesh.
  if (r.globe.placed) {
    record["globe"] = {{"frame_origin", vec(r.globe.frameOrigin)}, {"position_error", r.globe.positionError}};
    if (r.globe.hasBox) record["globe"]["box"] = {vec(r.globe.lo), vec(r.globe.hi)};
  }
  return record;
}

bool parseTileRecord(const nlohmann::json& j, TileResult* r) {
  try {
    r->key = {j.at("row").get<int64_t>(), j.at("col").get<int64_t>()};
    r->trianglesIn = j.at("triangles_in").get<int64_t>();
    r->trianglesOut = j.at("triangles_out").get<int64_t>();
    r->error.rmse = j.at("rmse").get<double>();
    r->error.max = j.at("max_error").get<double>();
    r->error.samples = j.at("samples").get<int64_t>();
    r->zmin = j.at("zmin").get<double>();
    r->zmax = j.at("zmax").get<double>();
    r->filledPixels = j.value("filled_pixels", int64_t{0});
    r->openPixels = j.value("open_pixels", int64_t{0});
    r->globe = GlobePlacement{};
    if (j.contains("globe")) {
      const nlohmann::json& g = j.at("globe");
      r->globe.placed = true;
      r->globe.frameOrigin = vec(g.at("frame_origin"));
      r->globe.positionError = g.at("position_error").get<double>();
      r->globe.hasBox = g.contains("box");
      if (r->globe.hasBox) r->globe.lo = vec(g.at("box").at(0)), r->globe.hi = vec(g.at("box").at(1));
    }
    r->hashesKnown = j.contains("inputs") && j.contains("sides") && j.contains("stitched");
    if (r->hashesKnown) {
      r->inputHash = std::stoull(j.at("inputs").get<std::string>());
      for (std::size_t s = 0; s < 4; ++s) {
        r->sideHashes[s] = std::stoull(j.at("sides").at(s).get<std::string>());
        r->stitchedWith[s] = std::stoull(j.at("stitched").at(s).get<std::string>());
      }
    }
    if (j.contains("piece") && j.contains("children")) {
      r->pieceHash = std::stoull(j.at("piece").get<std::string>());
      for (std::size_t s = 0; s < 4; ++s) r->childPieces[s] = std::stoull(j.at("children").at(s).get<std::string>());
    }
    r->files.clear();
    for (const auto& [name, sum] : j.at("files").items()) r->files.emplace_back(name, std::stoull(sum.get<std::string>()));
    r->status = Status::ok();
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

ManifestLocation ManifestLocation::ofRun(const fs::path& outDir) {
  return {outDir / ".landmesh", outDir / "tiles", outDir / ".landmesh" / "tmp", outDir.string()};
}

namespace {

// The records of a manifest file whose keys lie in `plan` (lines cut short skipped).
std::vector<TileResult> parseManifestLines(std::istream& in, const TilePlan& plan) {
  std::vector<TileResult> records;
  std::string line;
  while (std::getline(in, line)) {
    nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    TileResult r;
    if (j.is_discarded() || !parseTileRecord(j, &r)) continue;  // a line cut short by a crash
    if (r.key.row < 0 || r.key.col < 0 || r.key.row >= plan.Nh || r.key.col >= plan.Nw) continue;
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace

Manifest::~Manifest() {
  if (file_) std::fclose(file_);
}

Status Manifest::openForAppend() {
  const fs::path path = manifestPath();
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_) return Status::runtime("cannot write " + path.string() + ": " + std::strerror(errno));
  return Status::ok();
}

Status Manifest::create(const fs::path& dir, const nlohmann::json& fingerprint) {
  return create(ManifestLocation::ofRun(dir), fingerprint);
}

Status Manifest::create(const ManifestLocation& where, const nlohmann::json& fingerprint) {
  where_ = where;
  std::error_code ec;
  fs::remove(manifestPath(), ec);
  LANDMESH_RETURN_IF_ERROR(writeFileAtomic(where.folder / "run.json", where.tmpDir, fingerprint.dump(2) + "\n"));
  return openForAppend();
}

Status Manifest::resume(const fs::path& dir, const nlohmann::json& fingerprint, const TilePlan& plan,
                        std::map<int64_t, TileResult>* finished) {
  return resume(ManifestLocation::ofRun(dir), fingerprint, plan, finished);
}

Status Manifest::resume(const ManifestLocation& where, const nlohmann::json& fingerprint, const TilePlan& plan,
                        std::map<int64_t, TileResult>* finished) {
  where_ = where;
  finished->clear();
  std::string text;
  if (!readFile(where.folder / "run.json", &text).isOk()) return create(where, fingerprint);
  nlohmann::json previous = nlohmann::json::parse(text, nullptr, false);
  if (previous.is_discarded() || previous != fingerprint) {
    std::string what = "inputs or options";
    if (!previous.is_discarded() && previous.is_object()) {
      for (const auto& [key, value] : fingerprint.items()) {
        if (!previous.contains(key) || previous[key] != value) {
          what = key;
          break;
        }
      }
    }
    if (what == "version" && previous.contains("version") && previous["version"].is_string() &&
        fingerprint.contains("version") && fingerprint["version"].is_string())
      return Status::badInput("--resume: " + where.label + " was made by landmesh " +
                              previous["version"].get<std::string>() + ", this is landmesh " +
                              fingerprint["version"].get<std::string>() +
                              ", whose tiles and seams differ (run without --resume to start again)");
    return Status::badInput("--resume: " + where.label + " was made with other " + what +
                            " (run without --resume to start again)");
  }
  return reopenVerified(plan, finished);
}

Status Manifest::openForUpdate(const ManifestLocation& where, const TilePlan& plan,
                               std::map<int64_t, TileResult>* records) {
  where_ = where;
  records->clear();
  return reopenVerified(plan, records);
}

Status Manifest::reopenVerified(const TilePlan& plan, std::map<int64_t, TileResult>* finished) {
  // A tile's last line is its record (an --update appends a tile again).
  std::ifstream in(manifestPath());
  std::map<int64_t, TileResult> last;
  for (TileResult& r : parseManifestLines(in, plan)) last[plan.indexOf(r.key)] = std::move(r);
  std::string data;
  for (auto& [index, r] : last) {
    bool intact = !r.files.empty();
    for (const auto& [name, sum] : r.files) {
      intact = intact && readFile(where_.tilesDir / name, &data).isOk() && checksum64(data) == sum;
    }
    if (intact) {
      r.resumed = true;
      (*finished)[index] = std::move(r);
    }
  }
  // Rewrite the manifest with the verified tiles only.
  std::string rewritten;
  for (const auto& [index, r] : *finished) rewritten += tileRecord(r).dump() + "\n";
  LANDMESH_RETURN_IF_ERROR(writeFileAtomic(manifestPath(), where_.tmpDir, rewritten));
  return openForAppend();
}

Status Manifest::readRecords(const ManifestLocation& where, const TilePlan& plan,
                             std::map<int64_t, TileResult>* records) {
  const fs::path path = where.folder / "manifest.jsonl";
  std::ifstream in(path);
  if (!in) return Status::runtime("cannot read " + path.string());
  records->clear();
  for (TileResult& r : parseManifestLines(in, plan)) (*records)[plan.indexOf(r.key)] = std::move(r);  // the last line wins
  return Status::ok();
}

Status Manifest::append(const TileResult& r) {
  std::lock_guard lock(mutex_);
  if (!file_) return Status::runtime("manifest is not open");
  const std::string line = tileRecord(r).dump() + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    return Status::runtime("cannot write " + manifestPath().string() + ": " +
                           std::strerror(errno));
  return Status::ok();
}

}  // namespace landmesh
