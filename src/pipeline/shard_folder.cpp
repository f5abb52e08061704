#include "landmesh/pipeline/shard_folder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "landmesh/io/atomic_file.hpp"
#include "landmesh/pipeline/manifest.hpp"

namespace landmesh {
namespace fs = std::filesystem;

fs::path folderLockPath(const fs::path& outDir) { return outDir / ".landmesh" / "lock"; }
fs::path shardedRunPath(const fs::path& outDir) { return outDir / ".landmesh" / "sharded.json"; }

ShardPaths ShardPaths::of(const fs::path& outDir, int index) {
  ShardPaths p;
  p.folder = outDir / ".landmesh" / "shards" / std::to_string(index);
  p.lock = p.folder / "lock";
  p.state = p.folder / "state.json";
  p.seams = p.folder / "seams";
  p.pieces = p.folder / "pieces";
  p.tmp = p.folder / "tmp";
  return p;
}

fs::path ShardPaths::seamFile(TileKey tile) const { return seams / (tile.name() + ".seam"); }
fs::path ShardPaths::pieceFile(TileKey block) const { return pieces / (block.name() + ".piece"); }

Status ShardPaths::create() const {
  std::error_code ec;
  for (const fs::path& d : {seams, pieces, tmp}) {
    fs::create_directories(d, ec);
    if (ec) return Status::runtime("cannot create " + d.string() + ": " + ec.message());
  }
  return Status::ok();
}

namespace {

// The first difference between two sharded-run records, as one line.
std::string describeDifference(const nlohmann::json& ours, const nlohmann::json& theirs) {
  auto text = [](const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
  if (!theirs.is_object()) return "the folder's sharded.json is not a landmesh record";
  if (theirs.value("version", "") != ours.value("version", ""))
    return "the other shards are landmesh " + text(theirs.value("version", nlohmann::json("?"))) + ", this is " +
           text(ours["version"]) + " (their tiles and seams differ)";
  if (theirs.value("shards", nlohmann::json()) != ours["shards"])
    return "the other shards split the run into " + text(theirs.value("shards", nlohmann::json("?"))) + " shards";
  const nlohmann::json theirOptions = theirs.value("options", nlohmann::json::object());
  for (const auto& [name, value] : ours["options"].items()) {
    if (!theirOptions.contains(name)) return name + " is not recorded by the other shards";
    if (theirOptions[name] != value) {
      if (value.is_object() && value.contains("path"))  // an input file: path, size, modification time
        return name + " " + text(value["path"]) + " differs from the other shards' " +
               text(theirOptions[name].value("path", nlohmann::json("?"))) + " (path, size or modification time)";
      return name + " " + text(value) + " differs from the other shards' " + text(theirOptions[name]);
    }
  }
  for (const auto& [name, value] : theirOptions.items())
    if (!ours["options"].contains(name)) return "the other shards ran with " + name + " " + text(value);
  return "";
}

}  // namespace

Status recordShardedRun(const fs::path& outDir, const fs::path& tmpDir, const nlohmann::json& record,
                        const std::string& what) {
  const fs::path path = shardedRunPath(outDir);
  const fs::path tmp = tmpDir / ("sharded.json." + hostName() + "." + std::to_string(::getpid()) + ".tmp");
  std::string text;
  if (!fs::exists(path)) {
    LANDMESH_RETURN_IF_ERROR(writeFileAtomic(tmp, tmpDir, record.dump(2) + "\n"));
    // link(2) creates the name only if nobody did: the first shard's record wins.
    const int rc = ::link(tmp.c_str(), path.c_str());
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp, ec);
    if (rc != 0 && err != EEXIST) return Status::runtime("cannot create " + path.string() + ": " + std::strerror(err));
  }
  LANDMESH_RETURN_IF_ERROR(readFile(path, &text));
  const nlohmann::json theirs = nlohmann::json::parse(text, nullptr, false);
  const std::string difference = describeDifference(record, theirs);
  if (!difference.empty())
    return Status::badInput(what + ": " + difference + " (recorded in " + path.string() +
                            "; use the same options for every shard, or another folder)");
  return Status::ok();
}

Status readShardedRun(const fs::path& outDir, nlohmann::json* record) {
  const fs::path path = shardedRunPath(outDir);
  std::string text;
  if (!fs::exists(path) || !readFile(path, &text).isOk())
    return Status::badInput("--out " + outDir.string() + ": holds no sharded run (no " + path.string() +
                            "; run the shards with landmesh run --shard K/N first)");
  *record = nlohmann::json::parse(text, nullptr, false);
  if (record->is_discarded() || !record->is_object() || !record->contains("shards") || !(*record)["shards"].is_number_integer())
    return Status::badInput(path.string() + ": not a landmesh sharded-run record");
  return Status::ok();
}

const char* ShardState::phaseName(Phase p) {
  switch (p) {
    case Phase::kComplete: return "complete";
    case Phase::kFailed: return "failed";
    default: return "running";
  }
}

nlohmann::json shardStateToJson(const ShardState& s) {
  nlohmann::json parents = nlohmann::json::array();
  for (const auto& [level, r] : s.parents) {
    nlohmann::json j = tileRecord(r);
    j["level"] = level;
    parents.push_back(std::move(j));
  }
  return {{"shard", s.index},         {"shards", s.count},     {"state", ShardState::phaseName(s.phase)},
          {"host", s.host},           {"pid", s.pid},          {"started", s.started},
          {"ended", s.ended},         {"seconds", s.seconds},  {"cpu_seconds", s.cpuSeconds},
          {"tiles", s.tiles},         {"halo_computed", s.haloComputed}, {"halo_read", s.haloRead},
          {"error", s.error},         {"figures", s.figures},  {"parents", parents}};
}

bool parseShardState(const nlohmann::json& j, ShardState* s) {
  try {
    ShardState t;
    t.index = j.at("shard").get<int>();
    t.count = j.at("shards").get<int>();
    const std::string phase = j.at("state").get<std::string>();
    if (phase == "complete") t.phase = ShardState::Phase::kComplete;
    else if (phase == "failed") t.phase = ShardState::Phase::kFailed;
    else if (phase == "running") t.phase = ShardState::Phase::kRunning;
    else return false;
    t.host = j.at("host").get<std::string>();
    t.pid = j.at("pid").get<long>();
    t.started = j.at("started").get<std::string>();
    t.ended = j.at("ended").get<std::string>();
    t.seconds = j.at("seconds").get<double>();
    t.cpuSeconds = j.at("cpu_seconds").get<double>();
    t.tiles = j.at("tiles").get<int64_t>();
    t.haloComputed = j.at("halo_computed").get<int64_t>();
    t.haloRead = j.at("halo_read").get<int64_t>();
    t.error = j.at("error").get<std::string>();
    t.figures = j.at("figures");
    for (const auto& p : j.at("parents")) {
      TileResult r;
      if (!parseTileRecord(p, &r)) return false;
      t.parents.emplace_back(p.at("level").get<int>(), std::move(r));
    }
    *s = std::move(t);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

Status writeShardState(const ShardPaths& paths, const ShardState& s) {
  return writeFileAtomic(paths.state, paths.tmp, shardStateToJson(s).dump(1) + "\n");
}

Status readShardState(const ShardPaths& paths, ShardState* s) {
  std::string text;
  LANDMESH_RETURN_IF_ERROR(readFile(paths.state, &text));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !parseShardState(j, s)) return Status::runtime(paths.state.string() + ": not a shard state");
  return Status::ok();
}

namespace {

std::string joinShards(const std::vector<int>& shards) {
  std::string s = shards.size() == 1 ? "shard " : "shards ";
  for (std::size_t i = 0; i < shards.size(); ++i) {
    if (i > 0) s += i + 1 == shards.size() ? " and " : ", ";
    if (i == 8 && shards.size() > 10) return s + "... (" + std::to_string(shards.size()) + " in all)";
    s += std::to_string(shards[i]);
  }
  return s;
}

}  // namespace

Status checkShardsComplete(const fs::path& outDir, int count, std::vector<ShardState>* states) {
  states->assign(static_cast<std::size_t>(count), ShardState());
  std::vector<int> failed, running, stopped, missing;
  std::string firstFailure, firstRunner;
  for (int k = 0; k < count; ++k) {
    const ShardPaths paths = ShardPaths::of(outDir, k);
    ShardState& s = (*states)[static_cast<std::size_t>(k)];
    LockOwner owner;
    const bool locked = RunLock::isLocked(paths.lock, &owner);
    if (!fs::exists(paths.state)) {
      (locked ? running : missing).push_back(k);
      if (locked && firstRunner.empty()) firstRunner = owner.text();
      continue;
    }
    if (!readShardState(paths, &s).isOk() || s.index != k || s.count != count) {
      missing.push_back(k);
      continue;
    }
    if (locked) {
      running.push_back(k);
      if (firstRunner.empty()) firstRunner = owner.text();
    } else if (s.phase == ShardState::Phase::kFailed) {
      failed.push_back(k);
      if (firstFailure.empty()) firstFailure = s.error;
    } else if (s.phase == ShardState::Phase::kRunning) {
      stopped.push_back(k);
    }
  }
  std::vector<std::string> parts;
  if (!failed.empty()) parts.push_back(joinShards(failed) + " failed (" + firstFailure + ")");
  if (!running.empty()) parts.push_back(joinShards(running) + " still running (" + firstRunner + ")");
  if (!stopped.empty()) parts.push_back(joinShards(stopped) + " stopped before finishing");
  if (!missing.empty()) parts.push_back(joinShards(missing) + " never ran");
  if (parts.empty()) return Status::ok();
  std::string line = "finish: " + outDir.string() + ": not every shard of " + std::to_string(count) + " is complete: ";
  for (std::size_t i = 0; i < parts.size(); ++i) line += (i ? "; " : "") + parts[i];
  return Status::badInput(line + " (run those shards again with --resume, then finish)");
}

std::string describeRunningShard(const fs::path& outDir) {
  std::error_code ec;
  std::vector<int> shards;
  for (const auto& e : fs::directory_iterator(outDir / ".landmesh" / "shards", ec)) {
    const std::string name = e.path().filename().string();
    if (!name.empty() && name.size() < 8 && std::all_of(name.begin(), name.end(), ::isdigit)) shards.push_back(std::stoi(name));
  }
  std::sort(shards.begin(), shards.end());
  for (int k : shards) {
    LockOwner owner;
    if (RunLock::isLocked(ShardPaths::of(outDir, k).lock, &owner))
      return "shard " + std::to_string(k) + " (" + owner.text() + ")";
  }
  return "";
}

}  // namespace landmesh
