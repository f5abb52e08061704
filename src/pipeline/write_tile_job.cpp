#include "write_tile_job.hpp"

#include "guarded_stage.hpp"

namespace landmesh {

WrittenTile writeTileJob(const RunContext& ctx, const ReaderForTile& readerFor, WriteJob& job,
                         const std::map<int64_t, TileResult>& finished, bool withLod) {
  WrittenTile out;
  TileResult scratch = job.tile->result;
  out.forParent.key = scratch.key;
  guardedStage(scratch, [&] {
    TileReader* reader = ctx.ortho ? readerFor(scratch) : nullptr;
    if (!scratch.status.isOk()) {
      out.result = std::make_shared<TileResult>(scratch);
      return;
    }
    auto done = finished.find(ctx.plan.indexOf(scratch.key));
    if (done != finished.end()) {  // finished earlier: only its seams or its parent's piece were needed
      if (withLod) writeStage(ctx, reader, job, &out.forParent, false);
      out.result = std::make_shared<TileResult>(done->second);
      return;
    }
    out.result = writeStage(ctx, reader, job, withLod ? &out.forParent : nullptr);
  });
  if (!out.result) out.result = std::make_shared<TileResult>(scratch);
  if (withLod && !out.forParent.piece && out.forParent.status.isOk()) {
    out.forParent.status = !out.result->status.isOk() ? out.result->status
                       : !scratch.status.isOk()   ? scratch.status
                                                  : Status::runtime("tile " + scratch.key.name() + ": no mesh for its parent");
  }
  return out;
}

}  // namespace landmesh
