#include "seam_stage.hpp"

#include <string>

namespace landmesh {

std::vector<WritePtr> seamStage(const RunContext& ctx, SeamBoard& board, ParkedPtr parked, RunTotals& totals) {
  std::vector<WritePtr> ready;
  try {
    ready = board.add(std::move(parked));
  } catch (const std::exception& e) {
    totals.fatal(Status::runtime(std::string("seam merge: ") + e.what()));
  }
  std::size_t held = 0;
  board.forEachHeldNewestFirst([&](ParkedTile& t) { held += t.heldBytes(); });
  const std::size_t budget = static_cast<std::size_t>(ctx.config.parkMb) << 20;
  board.forEachHeldNewestFirst([&](ParkedTile& t) {
    if (held <= budget || t.heldBytes() == 0) return;
    const std::size_t bytes = t.heldBytes();
    Status s = t.spill((ctx.tmpDir / ("spill_" + t.result.key.name() + ".bin")).string());
    if (!s.isOk()) {
      t.result.status = s.withContext("tile " + t.result.key.name());
      return;
    }
    held -= bytes;
    totals.noteSpilled();
  });
  totals.noteWaiting(board.waiting(), held);
  return ready;
}

}  // namespace landmesh
