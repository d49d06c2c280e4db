// SPDX-License-Identifier: MIT
// Every queue against the trivially correct ReferenceQueue (DynamO's event_sorters_test pattern).
#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "md/event_queue.hpp"

using namespace granshock;
using namespace granshock::md;

template <class Q>
class QueueTest : public ::testing::Test {};
using Queues = ::testing::Types<IndexedHeap, ReferenceQueue>;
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
