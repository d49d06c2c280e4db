// SPDX-License-Identifier: MIT
/// @file Priority queues over a fixed set of slots (one slot per particle plus a few for system
/// events). Each slot holds at most one key (its next event time); `update` changes it in
/// O(log n). Ties are broken by slot index, so the order of simultaneous events is deterministic.
///
/// Invariant (both classes): `top()` is the slot with the smallest (key, slot) pair among slots
/// whose key was set; keys may be +inf ("no event").
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

namespace granshock::md {

/// Indexed binary min-heap.
class IndexedHeap {
 public:
  void resize(std::size_t slots) {
    const std::size_t old = key_.size();
    key_.resize(slots, std::numeric_limits<double>::infinity());
    pos_.resize(slots, -1);
    for (std::size_t s = old; s < slots; ++s) insert(static_cast<std::int32_t>(s));
  }
  std::size_t size() const { return key_.size(); }
  double key(std::int32_t s) const { return key_[s]; }
  std::int32_t top() const { return heap_[0]; }
  std::size_t memory_bytes() const {
    return key_.capacity() * sizeof(double) + (pos_.capacity() + heap_.capacity()) * sizeof(std::int32_t);
  }
  double top_key() const { return key_[heap_[0]]; }
  void update(std::int32_t s, double k) {
    const double old = key_[s];
    key_[s] = k;
    if (less(k, s, old, s)) sift_up(pos_[s]);
    else sift_down(pos_[s]);
  }

 private:
  bool less(double ka, std::int32_t a, double kb, std::int32_t b) const {
    return ka < kb || (ka == kb && a < b);
  }
  bool less_slot(std::int32_t a, std::int32_t b) const { return less(key_[a], a, key_[b], b); }
  void insert(std::int32_t s) {
    heap_.push_back(s);
    pos_[s] = static_cast<std::int32_t>(heap_.size() - 1);
    sift_up(pos_[s]);
  }
  void sift_up(std::int32_t i) {
    const std::int32_t s = heap_[i];
    while (i > 0) {
      const std::int32_t p = (i - 1) >> 1;
      if (!less_slot(s, heap_[p])) break;
      heap_[i] = heap_[p];
      pos_[heap_[i]] = i;
      i = p;
    }
    heap_[i] = s;
    pos_[s] = i;
  }
  void sift_down(std::int32_t i) {
    const std::int32_t n = static_cast<std::int32_t>(heap_.size());
    const std::int32_t s = heap_[i];
    while (true) {
      std::int32_t c = 2 * i + 1;
      if (c >= n) break;
      if (c + 1 < n && less_slot(heap_[c + 1], heap_[c])) ++c;
      if (!less_slot(heap_[c], s)) break;
      heap_[i] = heap_[c];
      pos_[heap_[i]] = i;
      i = c;
    }
    heap_[i] = s;
    pos_[s] = i;
  }
  std::vector<double> key_;
  std::vector<std::int32_t> pos_;
  std::vector<std::int32_t> heap_;
};

/// Trivially correct reference: a linear scan for the minimum. For tests only.
class ReferenceQueue {
 public:
  void resize(std::size_t slots) { key_.resize(slots, std::numeric_limits<double>::infinity()); }
  std::size_t size() const { return key_.size(); }
  double key(std::int32_t s) const { return key_[s]; }
  void update(std::int32_t s, double k) { key_[s] = k; }
  std::int32_t top() const {
    std::int32_t best = 0;
    for (std::int32_t s = 1; s < static_cast<std::int32_t>(key_.size()); ++s)
      if (key_[s] < key_[best]) best = s;
    return best;
  }
  double top_key() const { return key_[top()]; }

 private:
  std::vector<double> key_;
};

}  // namespace granshock::md
