#include "keep_tile_buffers.hpp"

#include <malloc.h>

namespace landmesh::app {

void keepTileBuffersInProcess() {
#ifdef M_MMAP_THRESHOLD
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

std::function<void(int64_t)> trimFreedMemoryEvery(int64_t everyTiles) {
  return [everyTiles](int64_t tilesDone) {
#ifdef M_MMAP_THRESHOLD
    if (everyTiles > 0 && tilesDone % everyTiles == 0) malloc_trim(0);
#else
    (void)everyTiles, (void)tilesDone;
#endif
  };
}

}  // namespace landmesh::app
