// A 4-ary min-heap, the collapse heap's edge queue (collapse_heap.cpp):
// half the depth of a binary heap, and stored three places on in a 64-byte
// aligned buffer, so that the four children of a node (4i + 1 .. 4i + 4)
// fill one cache line exactly; the smallest child is found without branches
// and the grandchildren's lines are prefetched while it is. The sift-down is
// what the heap stage waits on. (Greedy insertion keeps std's binary heap:
// its pushes mostly stay at the bottom, where a 4-ary heap's wider sift-up
// does not pay.)
//
// Entry: 16 bytes, with `unsigned __int128 key() const`, a total order
// (smallest pops first). Equal keys pop in an unspecified order, so the
// callers' keys are unique among the entries that matter (stale ones are
// skipped whichever comes first). Never throws but std::bad_alloc.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>
#include <vector>

namespace landmesh {

template <class Entry>
class QuadHeap {
  static_assert(sizeof(Entry) == 16, "four children per 64-byte line");

 public:
  bool empty() const { return n_ == 0; }
  std::size_t size() const { return n_; }
  const Entry& top() const { return at(0); }
  void push(const Entry& e) {
    reserve(n_ + 1);
    std::size_t i = n_++;
    const unsigned __int128 eKey = e.key();
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (!(eKey < at(parent).key())) break;
      at(i) = at(parent);
      i = parent;
    }
    at(i) = e;
  }
  void pop() {
    const Entry last = at(--n_);
    if (n_ > 0) siftDown(0, last);
  }
  // Replaces the contents by `entries` (heapified in O(n)).
  void assign(std::vector<Entry>&& entries) {
    n_ = 0;
    reserve(entries.size());
    std::copy(entries.begin(), entries.end(), buf_.get() + kOffset);
    n_ = entries.size();
    entries = {};
    if (n_ < 2) return;
    for (std::size_t i = (n_ - 2) / 4 + 1; i-- > 0;) siftDown(i, at(i));
  }
  // Drops the entries for which drop(e) holds.
  template <class Drop>
  void purge(Drop&& drop) {
    std::vector<Entry> kept;
    kept.reserve(n_ / 2);
    for (std::size_t i = 0; i < n_; ++i)
      if (!drop(at(i))) kept.push_back(at(i));
    assign(std::move(kept));
  }

 private:
  static constexpr std::size_t kOffset = 3;  // children of i at 4 (i + 1) + 0..3 in the buffer
  struct Free {
    void operator()(Entry* p) const { ::operator delete[](p, std::align_val_t(64)); }
  };
  Entry& at(std::size_t i) { return buf_.get()[i + kOffset]; }
  const Entry& at(std::size_t i) const { return buf_.get()[i + kOffset]; }
  void reserve(std::size_t n) {
    if (n + kOffset <= cap_) return;
    const std::size_t cap = std::max<std::size_t>(2 * cap_, n + kOffset + 64);
    std::unique_ptr<Entry[], Free> b(static_cast<Entry*>(::operator new[](cap * sizeof(Entry), std::align_val_t(64))));
    if (n_ > 0) std::copy(buf_.get() + kOffset, buf_.get() + kOffset + n_, b.get() + kOffset);
    buf_ = std::move(b);
    cap_ = cap;
  }
  void siftDown(std::size_t i, const Entry e) {
    const unsigned __int128 eKey = e.key();
    for (;;) {
      const std::size_t c0 = 4 * i + 1;
      if (c0 >= n_) break;
      if (4 * c0 + 1 < n_)  // the grandchildren's four lines, while the children are compared
        for (std::size_t k = 0; k < 4; ++k) __builtin_prefetch(buf_.get() + kOffset + 4 * (c0 + k) + 1);
      std::size_t best = c0;
      unsigned __int128 bestKey = at(c0).key();
      const std::size_t cEnd = std::min(c0 + 4, n_);
      for (std::size_t c = c0 + 1; c < cEnd; ++c) {
        const unsigned __int128 k = at(c).key();
        const bool less = k < bestKey;
        best = less ? c : best;
        bestKey = less ? k : bestKey;
      }
      if (!(bestKey < eKey)) break;
      at(i) = at(best);
      i = best;
    }
    at(i) = e;
  }
  std::unique_ptr<Entry[], Free> buf_;
  std::size_t n_ = 0, cap_ = 0;
};

}  // namespace landmesh
