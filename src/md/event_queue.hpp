// SPDX-License-Identifier: MIT
/// @file Priority queues over a fixed set of slots (one slot per particle plus a few for system
/// events). Each slot holds at most one key (its next event time). Ties are broken by slot index,
/// so the order of simultaneous events is deterministic.
///
/// Invariant (both classes): `top()` is the slot with the smallest (key, slot) pair among slots
/// whose key was set; keys may be +inf ("no event").
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace granshock::md {

/// A calendar queue (R. Brown, Commun. ACM 31, 1220 (1988); the layout of Smallenburg's EDMD,
/// arXiv:2201.01161): time is cut into buckets of width w; the events of the current bucket sit
/// in a small indexed binary heap ordered by (key, slot), those of the next B - 1 buckets in
/// unsorted intrusive lists of a ring, later ones in an overflow list swept once per B buckets.
/// An update is O(1) unless it lands in the current bucket (then O(log) of that bucket's size);
/// `top()` is the (key, slot) minimum, so the order of events, ties included, does not depend on
/// the structure (it is the binary heap's that the engine used before). The width adapts to the
/// event rate: it is set to kPerBucket mean spacings of the last kWindow pops whenever that
/// estimate is off by more than 2x (a rebuild, O(slots)); until the first estimate every event is
/// in the current bucket (a plain heap).
class CalendarQueue {
 public:
  void resize(std::size_t slots) {
    slot_.resize(slots);
    heap_.reserve(slots);
    if (ring_.empty()) ring_.assign(kMinRing, -1);
  }
  std::size_t size() const { return slot_.size(); }
  double key(std::int32_t s) const { return slot_[s].key; }
  std::size_t memory_bytes() const {
    return slot_.capacity() * sizeof(Slot) +
           (heap_.capacity() + ring_.capacity()) * sizeof(std::int32_t);
  }
  /// The slot with the smallest (key, slot); a slot with key +inf when nothing is scheduled.
  std::int32_t top() {
    while (heap_.empty()) {
      if (!advance()) return 0;  // nothing scheduled: every key is +inf
    }
    return heap_[0];
  }
  double top_key() { return key(top()); }
  /// The slot likely to be on top after the current one (the smaller child of the heap's root),
  /// or -1: for prefetching its data while the current event runs. No effect on the order.
  std::int32_t likely_next() const {
    const std::size_t n = heap_.size();
    if (n < 2) return -1;
    if (n == 2 || less(heap_[1], heap_[2])) return heap_[1];
    return heap_[2];
  }
  /// How often the buckets were rebuilt, and the bucket width (+inf before the first estimate).
  std::uint64_t rebuilds() const { return rebuilds_; }
  double width() const { return width_; }
  void update(std::int32_t s, double k) {
    Slot& sl = slot_[s];
    if (sl.where == kHeap && k != kInf && !(bucket(k) > cur_)) {  // stays in the heap: re-sift
      const bool later = k > sl.key;
      sl.key = k;
      if (later)
        sift_down(sl.hpos);
      else
        sift_up(sl.hpos);
      return;
    }
    if (sl.where != kNowhere) unlink(s);
    sl.key = k;
    place(s);
  }
  /// Called by the owner with each popped event's time: the width estimate (deterministic: a
  /// function of the event times only).
  void note_pop(double t) {
    if (window_count_ == 0) window_start_ = t;
    if (++window_count_ < kWindow) return;
    const double span = t - window_start_;
    window_count_ = 0;
    if (!(span > 0.0) || !std::isfinite(span)) return;
    const double w = kPerBucket * span / kWindow;
    if (std::isinf(width_) || w > 2.0 * width_ || w < 0.5 * width_) rebuild(w);
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr std::int32_t kNowhere = -1, kHeap = -2, kOverflow = -3;  // else: ring index
  static constexpr std::size_t kMinRing = 256;
  static constexpr int kWindow = 4096;
  static constexpr double kPerBucket = 6.0;  // 16: phi 0.05 4 % slower, phi 0.2 1 %

  /// Everything the queue keeps per slot, in one record (one cache line touched per update).
  struct Slot {
    double key = kInf;
    std::int32_t where = kNowhere;      // kNowhere, kHeap, kOverflow or a ring index
    std::int32_t link = -1, prev = -1;  // intrusive lists (ring buckets, overflow)
    std::int32_t hpos = -1;             // position in the heap
  };

  /// Bucket number of key k relative to the origin (monotone in k); huge for far keys. Keys
  /// before the origin (none after a rebuild) go to bucket 0 or below, floor's rule.
  double bucket(double k) const {
    if (std::isinf(width_)) return 0.0;
    const double x = (k - t0_) * inv_width_;
    // trunc = floor for x >= 0, and the cast is one instruction where floor is a libm sequence
    return x >= 0.0 && x < 9e15 ? static_cast<double>(static_cast<std::int64_t>(x)) : std::floor(x);
  }
  /// The ring bucket of bucket number b >= 0 (the ring's size is a power of two).
  std::int32_t ring_index(double b) const {
    return static_cast<std::int32_t>(static_cast<std::uint64_t>(b) & (ring_.size() - 1));
  }
  void place(std::int32_t s) {
    const double k = slot_[s].key;
    if (k == kInf) {
      slot_[s].where = kNowhere;
      return;
    }
    const double b = bucket(k);
    if (!(b > cur_)) {
      heap_push(s);
    } else if (b < cur_ + static_cast<double>(ring_.size())) {
      list_push(s, ring_index(b));
      ++in_ring_;
    } else {
      list_push(s, kOverflow);
    }
  }
  void unlink(std::int32_t s) {
    Slot& sl = slot_[s];
    const std::int32_t w = sl.where;
    if (w == kHeap)
      heap_erase(s);
    else {
      if (w >= 0) --in_ring_;
      const std::int32_t n = sl.link, p = sl.prev;
      if (p >= 0)
        slot_[p].link = n;
      else
        (w == kOverflow ? overflow_ : ring_[w]) = n;
      if (n >= 0) slot_[n].prev = p;
    }
    sl.where = kNowhere;
  }
  void list_push(std::int32_t s, std::int32_t w) {
    std::int32_t& head = (w == kOverflow) ? overflow_ : ring_[w];
    Slot& sl = slot_[s];
    sl.where = w;
    sl.prev = -1;
    sl.link = head;
    if (head >= 0) slot_[head].prev = s;
    head = s;
  }
  /// Moves to the next bucket (sweeping the overflow once per ring turn) and loads it into the
  /// heap; when the ring is empty it restarts at the overflow's earliest key. False if empty.
  bool advance() {
    if (in_ring_ == 0) {
      if (overflow_ < 0) return false;
      double m = kInf;
      for (std::int32_t s = overflow_; s >= 0; s = slot_[s].link) m = std::min(m, slot_[s].key);
      rebuild_from(m);
      return true;
    }
    cur_ += 1.0;
    if (cur_ >= next_sweep_) {
      next_sweep_ += static_cast<double>(ring_.size());
      std::int32_t s = overflow_;
      overflow_ = -1;
      while (s >= 0) {
        const std::int32_t n = slot_[s].link;
        place(s);
        s = n;
      }
    }
    const std::int32_t r = ring_index(cur_);
    std::int32_t s = ring_[r];
    ring_[r] = -1;
    while (s >= 0) {
      const std::int32_t n = slot_[s].link;
      --in_ring_;
      heap_push(s);
      s = n;
    }
    return true;
  }
  void rebuild(double w) {
    ++rebuilds_;
    width_ = w;
    inv_width_ = 1.0 / w;
    std::size_t ring = kMinRing;
    while (ring < slot_.size()) ring *= 2;
    ring_.assign(ring, -1);
    double m = kInf;
    for (const Slot& sl : slot_) m = std::min(m, sl.key);
    rebuild_from(m);
  }
  void rebuild_from(double origin) {
    t0_ = std::isfinite(origin) ? origin : 0.0;
    cur_ = 0.0;
    next_sweep_ = static_cast<double>(ring_.size());
    heap_.clear();
    std::fill(ring_.begin(), ring_.end(), -1);
    overflow_ = -1;
    in_ring_ = 0;
    for (Slot& sl : slot_) {
      sl.where = kNowhere;
      sl.hpos = -1;
    }
    for (std::size_t s = 0; s < slot_.size(); ++s) place(static_cast<std::int32_t>(s));
  }

  // the current bucket's indexed binary heap, ordered by (key, slot)
  bool less(std::int32_t a, std::int32_t b) const {
    const double ka = slot_[a].key, kb = slot_[b].key;
    return ka < kb || (ka == kb && a < b);
  }
  void heap_push(std::int32_t s) {
    slot_[s].where = kHeap;
    heap_.push_back(s);
    sift_up(static_cast<std::int32_t>(heap_.size() - 1));
  }
  void heap_erase(std::int32_t s) {
    const std::int32_t i = slot_[s].hpos;
    const std::int32_t last = heap_.back();
    heap_.pop_back();
    slot_[s].hpos = -1;
    if (last == s) return;
    heap_[i] = last;
    slot_[last].hpos = i;
    sift_up(i);
    sift_down(slot_[last].hpos);
  }
  void sift_up(std::int32_t i) {
    const std::int32_t e = heap_[i];
    while (i > 0) {
      const std::int32_t p = (i - 1) >> 1;
      if (!less(e, heap_[p])) break;
      heap_[i] = heap_[p];
      slot_[heap_[i]].hpos = i;
      i = p;
    }
    heap_[i] = e;
    slot_[e].hpos = i;
  }
  void sift_down(std::int32_t i) {
    const auto n = static_cast<std::int32_t>(heap_.size());
    const std::int32_t e = heap_[i];
    while (true) {
      std::int32_t c = 2 * i + 1;
      if (c >= n) break;
      if (c + 1 < n && less(heap_[c + 1], heap_[c])) ++c;
      if (!less(heap_[c], e)) break;
      heap_[i] = heap_[c];
      slot_[heap_[i]].hpos = i;
      i = c;
    }
    heap_[i] = e;
    slot_[e].hpos = i;
  }

  std::vector<Slot> slot_;
  std::vector<std::int32_t> heap_;  // the current bucket's slots
  std::vector<std::int32_t> ring_;
  std::int32_t overflow_ = -1;
  std::size_t in_ring_ = 0;
  double width_ = kInf, inv_width_ = 0.0, t0_ = 0.0, cur_ = 0.0, next_sweep_ = kInf;
  double window_start_ = 0.0;
  int window_count_ = 0;
  std::uint64_t rebuilds_ = 0;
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
