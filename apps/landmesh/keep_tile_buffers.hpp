// The landmesh application's allocator policy (glibc), process-wide and so
// the application's decision, not the library's.
#pragma once

#include <cstdint>
#include <functional>

namespace landmesh::app {

// Every tile allocates and frees the same large buffers (grid, grid mesh,
// simplifier: about 20 MB at the default tile size). Above glibc's mmap
// threshold each would be a fresh mapping, faulted in page by page for
// every tile, and page faults are costly on virtual machines. So blocks up
// to 64 MB come from the heap and stay in the process between tiles (mmap
// threshold 64 MB, trim threshold 256 MB). Without glibc this does nothing.
void keepTileBuffersInProcess();

// A RunConfig::afterTile hook that returns freed memory to the system after
// every `everyTiles` tiles, so that a long run's resident memory does not
// creep up with heap fragmentation. Not after every tile: each trim also
// hands back pages the next tiles fault in again (GDAL's cache blocks above
// all). bench/results/ holds the measurements behind kTrimEveryTiles.
std::function<void(int64_t)> trimFreedMemoryEvery(int64_t everyTiles);
inline constexpr int64_t kTrimEveryTiles = 96;

}  // namespace landmesh::app
