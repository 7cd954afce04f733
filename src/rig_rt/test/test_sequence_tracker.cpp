#include <gtest/gtest.h>

#include "rig_rt/sequence_tracker.h"

using rig_rt::SequenceTracker;
using R = SequenceTracker::Result;

TEST(SequenceTracker, InOrderStream) {
  SequenceTracker t;
  EXPECT_EQ(t.update(10), R::kFirst);
  for (std::uint32_t s = 11; s < 100; ++s) EXPECT_EQ(t.update(s), R::kInOrder);
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.lossRatio(), 0.0);
}

TEST(SequenceTracker, GapCountsLostPackets) {
  SequenceTracker t;
  t.update(1);
  EXPECT_EQ(t.update(5), R::kGap);  // 2, 3, 4 missing
  EXPECT_EQ(t.lost(), 3u);
  EXPECT_EQ(t.gaps(), 1u);
  EXPECT_DOUBLE_EQ(t.lossRatio(), 3.0 / 5.0);
}

TEST(SequenceTracker, DuplicateAndLateArePoliced) {
  SequenceTracker t;
  t.update(1);
  t.update(2);
  EXPECT_EQ(t.update(2), R::kDuplicate);
  EXPECT_EQ(t.update(4), R::kGap);
  EXPECT_EQ(t.lost(), 1u);
  EXPECT_EQ(t.update(3), R::kOutOfOrder);  // late, not lost after all
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.update(3), R::kDuplicate);  // and a second copy of it is a duplicate
  EXPECT_EQ(t.update(1), R::kDuplicate);
  EXPECT_EQ(t.duplicates(), 3u);
  EXPECT_EQ(t.outOfOrder(), 1u);
  EXPECT_FALSE(SequenceTracker::isNewest(R::kOutOfOrder));
  EXPECT_TRUE(SequenceTracker::isNewest(R::kGap));
}

TEST(SequenceTracker, WrapsAround32Bits) {
  SequenceTracker t;
  t.update(0xFFFFFFFEu);
  EXPECT_EQ(t.update(0xFFFFFFFFu), R::kInOrder);
  EXPECT_EQ(t.update(0u), R::kInOrder);
  EXPECT_EQ(t.update(2u), R::kGap);
  EXPECT_EQ(t.lost(), 1u);
  EXPECT_EQ(t.update(0xFFFFFFFFu), R::kDuplicate);
}

TEST(SequenceTracker, BigJumpForwardIsAGap) {
  SequenceTracker t;
  t.update(100);
  EXPECT_EQ(t.update(100 + 1000), R::kGap);
  EXPECT_EQ(t.lost(), 999u);
  // The history was cleared by the jump: an old number is out of order, not a duplicate.
  EXPECT_EQ(t.update(100 + 999), R::kOutOfOrder);
}

TEST(SequenceTracker, SenderRestartResyncs) {
  SequenceTracker t(3);
  for (std::uint32_t s = 5000; s < 5010; ++s) t.update(s);
  // Controller rebooted: counts from 1 again.
  EXPECT_EQ(t.update(1), R::kOutOfOrder);
  EXPECT_EQ(t.update(2), R::kOutOfOrder);
  EXPECT_EQ(t.update(3), R::kFirst);
  EXPECT_EQ(t.update(4), R::kInOrder);
  EXPECT_EQ(t.resyncs(), 1u);
}
