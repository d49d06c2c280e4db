// SPDX-License-Identifier: MIT
// Every queue against the trivially correct ReferenceQueue (DynamO's event_sorters_test pattern).
#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "md/event_queue.hpp"

using namespace granshock;
using namespace granshock::md;

template <class Q>
class QueueTest : public ::testing::Test {};
using Queues = ::testing::Types<CalendarQueue, ReferenceQueue>;
TYPED_TEST_SUITE(QueueTest, Queues);

TYPED_TEST(QueueTest, AgreesWithReferenceOnRandomUpdates) {
  for (int size : {1, 2, 7, 100, 1000}) {
    TypeParam q;
    ReferenceQueue ref;
    q.resize(size);
    ref.resize(size);
    Rng rng(RngPurpose::bootstrap, size);
    for (int op = 0; op < 20000; ++op) {
      const auto s = static_cast<std::int32_t>(rng.next() % size);
      double k = rng.uniform() * 100;
      const auto r = rng.next() % 10;
      if (r == 0) k = std::numeric_limits<double>::infinity();
      if (r == 1) k = 42.0;  // exact ties: broken by slot index
      q.update(s, k);
      ref.update(s, k);
      ASSERT_EQ(q.top(), ref.top()) << "size " << size << " op " << op;
      ASSERT_EQ(q.top_key(), ref.top_key());
    }
  }
}

TYPED_TEST(QueueTest, GrowKeepsKeys) {
  TypeParam q;
  q.resize(3);
  q.update(0, 5.0);
  q.update(1, 2.0);
  q.update(2, 9.0);
  q.resize(10);
  EXPECT_EQ(q.top(), 1);
  q.update(7, 1.0);
  EXPECT_EQ(q.top(), 7);
  q.update(7, std::numeric_limits<double>::infinity());
  EXPECT_EQ(q.top(), 1);
}

// The event loop's pattern: pop the earliest slot, give it a later key (exponential waiting times,
// some never, some simultaneous), with the event rate changing 100-fold twice so that a calendar
// rebuilds its buckets, and far-future keys that go to its overflow. The order must be the
// reference's, ties by slot included.
TYPED_TEST(QueueTest, AgreesWithReferenceInAnEventLoop) {
  for (int size : {1, 5, 300, 3000}) {
    TypeParam q;
    ReferenceQueue ref;
    q.resize(size);
    ref.resize(size);
    Rng rng(RngPurpose::bootstrap, 1000 + size);
    for (int s = 0; s < size; ++s) {
      const double k = rng.uniform();
      q.update(s, k);
      ref.update(s, k);
    }
    double now = 0.0;
    for (int op = 0; op < 60000; ++op) {
      const auto s = q.top();
      ASSERT_EQ(s, ref.top()) << "size " << size << " op " << op;
      ASSERT_EQ(q.key(s), ref.top_key());
      if (q.key(s) == std::numeric_limits<double>::infinity()) break;
      now = q.key(s);
      if constexpr (requires { q.note_pop(now); }) q.note_pop(now);
      const double scale = (op / 15000) % 2 ? 0.01 : 1.0;  // the rate changes 100-fold
      const auto r = rng.next() % 100;
      double k = now - scale * std::log(1.0 - rng.uniform());
      if (r == 0)
        k = std::numeric_limits<double>::infinity();
      else if (r < 5)
        k = now;  // simultaneous: ties broken by slot
      else if (r < 8)
        k = now + 1e3 * scale;  // far future
      q.update(s, k);
      ref.update(s, k);
      if (r == 9) {  // an unrelated slot moves too (a partner's re-prediction)
        const auto o = static_cast<std::int32_t>(rng.next() % size);
        const double ko = std::max(now, ref.key(o) == std::numeric_limits<double>::infinity()
                                            ? now + scale
                                            : now + 0.5 * scale);
        q.update(o, ko);
        ref.update(o, ko);
      }
    }
    if constexpr (requires { q.rebuilds(); }) {
      if (size >= 300) {
        EXPECT_GE(q.rebuilds(), 3u) << "size " << size;  // the calendar was exercised
      }
    }
  }
}
