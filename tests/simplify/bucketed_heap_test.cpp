// The collapse heap's binned queue (bucketed_heap.hpp) against a sorted
// order, through pushes below, into and above the current bin.
#include "landmesh/simplify/bucketed_heap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace landmesh {
namespace {

struct TestEntry {
  uint32_t id, unused, lo, hi;  // key: hi, then lo, then id
  unsigned __int128 key() const {
    unsigned __int128 k;
    std::memcpy(&k, this, sizeof k);
    return k;
  }
};
uint32_t binOf(const TestEntry& e) { return e.hi >> 4; }  // 16 bins
using Queue = BucketedHeap<TestEntry, &binOf, 16>;

TEST(BucketedHeap, PopsInKeyOrderThroughPushesPopsAndPurges) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<uint32_t> his(0, 255), los(0, 3), op(0, 9);
  Queue queue;
  std::vector<TestEntry> ref, start;
  auto less = [](const TestEntry& x, const TestEntry& y) { return x.key() < y.key(); };
  for (uint32_t i = 0; i < 200; ++i) start.push_back({i, 0, los(rng), his(rng)});
  ref = start;
  queue.assign(std::move(start));
  uint32_t id = 1000;
  for (int step = 0; step < 20000; ++step) {
    const uint32_t o = op(rng);
    if (o < 5) {
      // Keys near the current minimum as well as anywhere: pushes into and below the current bin.
      uint32_t hi = his(rng);
      if (o == 0 && !ref.empty()) {
        const uint32_t lowest = std::min_element(ref.begin(), ref.end(), less)->hi;
        hi = lowest - std::min<uint32_t>(lowest, hi % 4);
      }
      const TestEntry e{id++, 0, los(rng), hi};
      queue.push(e);
      ref.push_back(e);
    } else if (o < 9 && !ref.empty()) {
      auto it = std::min_element(ref.begin(), ref.end(), less);
      ASSERT_EQ(queue.top().key(), it->key()) << "step " << step;
      queue.pop();
      ref.erase(it);
    } else if (o == 9) {
      auto drop = [&](const TestEntry& e) { return e.id % 5 == uint32_t(step) % 5; };
      queue.purge(drop);
      ref.erase(std::remove_if(ref.begin(), ref.end(), drop), ref.end());
    }
    ASSERT_EQ(queue.size(), ref.size());
    ASSERT_EQ(queue.empty(), ref.empty());
  }
  std::sort(ref.begin(), ref.end(), less);
  for (const TestEntry& e : ref) {
    ASSERT_FALSE(queue.empty());
    EXPECT_EQ(queue.top().key(), e.key());
    queue.pop();
  }
  EXPECT_TRUE(queue.empty());
}

TEST(BucketedHeap, StartsEmptyAndTakesPushes) {
  Queue queue;
  queue.assign({});
  EXPECT_TRUE(queue.empty());
  queue.push({1, 0, 0, 200});
  queue.push({2, 0, 0, 3});
  EXPECT_EQ(queue.top().id, 2u);
  queue.pop();
  EXPECT_EQ(queue.top().id, 1u);
  queue.pop();
  EXPECT_TRUE(queue.empty());
}

}  // namespace
}  // namespace landmesh
