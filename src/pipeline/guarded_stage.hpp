// A stage body whose escaping exception (an allocation failure) becomes the
// tile's status instead of cancelling the flow graph.
#pragma once

#include <exception>
#include <string>

#include "landmesh/pipeline/tile_work.hpp"

namespace landmesh {

template <class F>
void guardedStage(TileResult& r, F&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    r.status = Status::runtime(std::string("tile ") + r.key.name() + ": " + e.what());
  }
}

}  // namespace landmesh
