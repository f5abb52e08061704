// A min-queue for the collapse heap (collapse_heap.cpp) that pops in exact
// key order like one heap over all entries but keeps the heap it sifts
// small: entries are binned by the top bits of their key; only the lowest
// non-empty bin is a heap (QuadHeap), the others are plain arrays that
// become the heap in turn. An entry pushed into or below the current bin
// joins its heap, so the heap's top is always the smallest entry. A pop
// then sifts through the few thousand entries of one bin, in cache, instead
// of through every queued edge of the tile.
//
// Entry: as QuadHeap's (16 bytes, `unsigned __int128 key() const`, a total
// order); `bin(e)` maps an entry to its bin, monotone in the key. Never
// throws but std::bad_alloc.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "landmesh/simplify/quad_heap.hpp"

namespace landmesh {

template <class Entry, uint32_t (*Bin)(const Entry&), uint32_t kBins>
class BucketedHeap {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  const Entry& top() {
    settle();
    return heap_.top();
  }
  void pop() {
    settle();
    heap_.pop();
    --size_;
  }
  void push(const Entry& e) {
    const uint32_t b = Bin(e);
    if (b <= current_) heap_.push(e);
    else bins_[b].push_back(e);
    ++size_;
  }
  // Replaces the contents by `entries`.
  void assign(std::vector<Entry>&& entries) {
    bins_.assign(kBins, {});
    heap_.assign({});
    size_ = entries.size();
    current_ = 0;
    for (const Entry& e : entries) bins_[Bin(e)].push_back(e);
    entries = {};
    current_ = kBins;  // no heap yet: the first settle() takes the lowest bin
    for (uint32_t b = 0; b < kBins && current_ == kBins; ++b)
      if (!bins_[b].empty()) current_ = b, heap_.assign(std::move(bins_[b])), bins_[b] = {};
  }
  // Drops the entries for which drop(e) holds.
  template <class Drop>
  void purge(Drop&& drop) {
    heap_.purge(drop);
    size_ = heap_.size();
    for (std::vector<Entry>& bin : bins_) {
      std::size_t kept = 0;
      for (const Entry& e : bin)
        if (!drop(e)) bin[kept++] = e;
      bin.resize(kept);
      size_ += kept;
    }
  }

 private:
  // The heap empty but entries left: the next non-empty bin becomes it.
  void settle() {
    while (heap_.empty()) {
      ++current_;
      if (!bins_[current_].empty()) {
        heap_.assign(std::move(bins_[current_]));
        bins_[current_] = {};
      }
    }
  }

  std::vector<std::vector<Entry>> bins_;
  QuadHeap<Entry> heap_;
  uint32_t current_ = 0;
  std::size_t size_ = 0;
};

}  // namespace landmesh
