#include "landmesh/pipeline/seam_board.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace landmesh {

Status ParkedTile::spill(const std::string& path) {
  const uint64_t meshBytes = packedMesh.size();
  std::string data(reinterpret_cast<const char*>(&meshBytes), sizeof meshBytes);
  data.append(reinterpret_cast<const char*>(packedMesh.data()), packedMesh.size());
  data.append(reinterpret_cast<const char*>(packedGrid.data()), packedGrid.size());
  const std::filesystem::path p(path);
  LANDMESH_RETURN_IF_ERROR(writeFileAtomic(p, p.parent_path(), data));
  std::vector<uint8_t>().swap(packedMesh);
  std::vector<uint8_t>().swap(packedGrid);
  spillPath = path;
  return Status::ok();
}

Status ParkedTile::unspill() {
  if (spillPath.empty()) return Status::ok();
  std::string data;
  LANDMESH_RETURN_IF_ERROR(readFile(spillPath, &data));
  uint64_t meshBytes = 0;
  if (data.size() < sizeof meshBytes) return Status::runtime(spillPath + ": spilled tile is truncated");
  std::memcpy(&meshBytes, data.data(), sizeof meshBytes);
  if (data.size() < sizeof meshBytes + meshBytes) return Status::runtime(spillPath + ": spilled tile is truncated");
  const auto* p = reinterpret_cast<const uint8_t*>(data.data()) + sizeof meshBytes;
  packedMesh.assign(p, p + meshBytes);
  packedGrid.assign(p + meshBytes, reinterpret_cast<const uint8_t*>(data.data()) + data.size());
  std::error_code ec;
  std::filesystem::remove(spillPath, ec);
  spillPath.clear();
  return Status::ok();
}

bool SeamBoard::hasNeighbour(TileKey k, Side side) const {
  switch (side) {
    case kWest: return plan_.hasWest(k);
    case kEast: return plan_.hasEast(k);
    case kNorth: return plan_.hasNorth(k);
    default: return plan_.hasSouth(k);
  }
}

TileKey SeamBoard::neighbour(TileKey k, Side side) const {
  switch (side) {
    case kWest: return {k.row, k.col - 1};
    case kEast: return {k.row, k.col + 1};
    case kNorth: return {k.row - 1, k.col};
    default: return {k.row + 1, k.col};
  }
}

int64_t SeamBoard::seamId(TileKey k, Side side) const {
  // The reference (west or north) tile of the pair owns the id.
  const TileKey ref = (side == kWest || side == kNorth) ? neighbour(k, side) : k;
  const bool vertical = side == kWest || side == kEast;
  return 2 * plan_.indexOf(ref) + (vertical ? 0 : 1);
}

void SeamBoard::mergeIfBothPresent(TileKey k, Side side) {
  const TileKey n = neighbour(k, side);
  auto self = tiles_.find(plan_.indexOf(k));
  auto other = tiles_.find(plan_.indexOf(n));
  if (self != tiles_.end() && absent_.count(plan_.indexOf(n))) {
    Seam& seam = seams_[seamId(k, side)];
    seam.ready = true;
    seam.stitched = false;
    seam.consumers = 1;  // the absent tile never takes it
    return;
  }
  if (self == tiles_.end() || other == tiles_.end()) return;
  Seam& seam = seams_[seamId(k, side)];
  if (seam.ready) return;
  const bool vertical = side == kWest || side == kEast;
  const bool selfIsReference = side == kEast || side == kSouth;
  const ParkedTile& ref = selfIsReference ? *self->second.tile : *other->second.tile;
  const ParkedTile& moved = selfIsReference ? *other->second.tile : *self->second.tile;
  seam.ready = true;
  seam.stitched = ref.result.status.isOk() && moved.result.status.isOk();
  seam.refSide = ref.result.sideHashes[vertical ? kEast : kSouth];
  seam.movedSide = moved.result.sideHashes[vertical ? kWest : kNorth];
  if (seam.stitched) {
    seam.points = mergeSeam(ref.sides[vertical ? kEast : kSouth], moved.sides[vertical ? kWest : kNorth], options_);
  }
}

bool SeamBoard::allSeamsReady(TileKey k) const {
  for (int s = 0; s < 4; ++s) {
    const Side side = static_cast<Side>(s);
    if (!hasNeighbour(k, side)) continue;
    auto it = seams_.find(seamId(k, side));
    if (it == seams_.end() || !it->second.ready) return false;
  }
  return true;
}

WritePtr SeamBoard::release(TileKey k) {
  auto job = std::make_shared<WriteJob>();
  auto it = tiles_.find(plan_.indexOf(k));
  job->tile = std::move(it->second.tile);
  tiles_.erase(it);
  for (int s = 0; s < 4; ++s) {
    const Side side = static_cast<Side>(s);
    if (!hasNeighbour(k, side)) continue;
    auto seamIt = seams_.find(seamId(k, side));
    Seam& seam = seamIt->second;
    job->stitched[s] = seam.stitched;
    // The other tile's side: this tile is the pair's reference on its east
    // and south sides.
    if (seam.stitched) job->stitchedWith[s] = side == kEast || side == kSouth ? seam.movedSide : seam.refSide;
    if (++seam.consumers == 2) {
      job->merged[s] = std::move(seam.points);
      seams_.erase(seamIt);
    } else {
      job->merged[s] = seam.points;
    }
  }
  // The tile's seam sides were consumed by the merges; free them now.
  for (auto& side : job->tile->sides) std::vector<SeamPoint>().swap(side);
  return job;
}

std::vector<WritePtr> SeamBoard::add(ParkedPtr tile) {
  const TileKey k = tile->result.key;
  tiles_[plan_.indexOf(k)] = Entry{std::move(tile)};
  maxWaiting_ = std::max(maxWaiting_, tiles_.size());
  for (int s = 0; s < 4; ++s) {
    if (hasNeighbour(k, static_cast<Side>(s))) mergeIfBothPresent(k, static_cast<Side>(s));
  }
  std::vector<TileKey> candidates{k};
  for (int s = 0; s < 4; ++s) {
    if (hasNeighbour(k, static_cast<Side>(s))) candidates.push_back(neighbour(k, static_cast<Side>(s)));
  }
  std::sort(candidates.begin(), candidates.end(),
            [&](TileKey a, TileKey b) { return plan_.indexOf(a) < plan_.indexOf(b); });
  std::vector<WritePtr> ready;
  for (TileKey c : candidates) {
    if (tiles_.count(plan_.indexOf(c)) && allSeamsReady(c)) ready.push_back(release(c));
  }
  return ready;
}

}  // namespace landmesh
