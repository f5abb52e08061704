// The 4-ary queue of the collapse heap (quad_heap.hpp) against a sorted order.
#include "landmesh/simplify/quad_heap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace landmesh {
namespace {

struct TestEntry {
  float cost;
  uint32_t a, b, stamp;
  unsigned __int128 key() const {
    uint32_t u;
    const float c = cost + 0.0f;
    std::memcpy(&u, &c, sizeof u);
    u = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
    return (unsigned __int128)((uint64_t(u) << 32) | a) << 32 | b;
  }
};

// Pops come out in key order through any mix of pushes, pops, assign and
// purge (negative costs, -0 and ties on the cost included).
TEST(QuadHeap, PopsInKeyOrderThroughPushesPopsAndPurges) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> costs(-20, 20), ids(0, 400), op(0, 9);
  QuadHeap<TestEntry> heap;
  std::vector<TestEntry> ref;
  auto refLess = [](const TestEntry& x, const TestEntry& y) { return x.key() < y.key(); };
  std::vector<TestEntry> start;
  for (int i = 0; i < 300; ++i)
    start.push_back({float(costs(rng)) * 0.25f, uint32_t(ids(rng)), uint32_t(ids(rng)), uint32_t(i)});
  start.push_back({-0.0f, 1, 2, 0});
  start.push_back({0.0f, 1, 3, 0});
  ref = start;
  heap.assign(std::move(start));
  for (int step = 0; step < 20000; ++step) {
    const int o = op(rng);
    if (o < 5) {
      const TestEntry e{float(costs(rng)) * 0.25f, uint32_t(ids(rng)), uint32_t(ids(rng)), uint32_t(step)};
      heap.push(e);
      ref.push_back(e);
    } else if (o < 9 && !ref.empty()) {
      auto it = std::min_element(ref.begin(), ref.end(), refLess);
      ASSERT_EQ(heap.top().key(), it->key()) << "step " << step;
      heap.pop();
      ref.erase(it);
    } else if (o == 9) {
      auto drop = [&](const TestEntry& e) { return e.stamp % 3 == uint32_t(step) % 3; };
      heap.purge(drop);
      ref.erase(std::remove_if(ref.begin(), ref.end(), drop), ref.end());
    }
    ASSERT_EQ(heap.size(), ref.size());
  }
  std::sort(ref.begin(), ref.end(), refLess);
  for (const TestEntry& e : ref) {
    ASSERT_FALSE(heap.empty());
    EXPECT_EQ(heap.top().key(), e.key());
    heap.pop();
  }
  EXPECT_TRUE(heap.empty());
}

}  // namespace
}  // namespace landmesh
