// The lock-free hand-over between the I/O thread and the cycle thread.

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <string>
#include <thread>

#include "sg/rt/pose_mailbox.hpp"

namespace sg::rt {
namespace {

PoseSample sample(std::string_view id, double x, std::int8_t closed = -1) {
  return PoseSample{id, "cube", {x, 0, 0}, {0, 0, 0, 1}, closed};
}

TEST(PoseMailbox, NothingToTakeBeforeAPublish) {
  PoseMailbox sut(4);
  PoseFrame f;
  EXPECT_FALSE(sut.take(f));
  EXPECT_FALSE(sut.publish()) << "an empty buffer is not handed over";
}

TEST(PoseMailbox, NewestPosePerObjectWinsAndNoObjectIsLost) {
  PoseMailbox sut(4);
  sut.put(sample("a", 1), 100'000'000);
  sut.put(sample("b", 2), 100'000'000);
  // A later frame that does not list b; an epoch time, kept to the ns.
  sut.put(sample("a", 3), 1'700'000'000'123'456'789);
  ASSERT_TRUE(sut.publish());
  PoseFrame f;
  ASSERT_TRUE(sut.take(f));
  ASSERT_EQ(f.samples.size(), 2u);
  EXPECT_EQ(f.samples[0].id, "a");
  EXPECT_EQ(f.samples[0].position[0], 3);
  EXPECT_EQ(f.samples[1].id, "b");
  EXPECT_EQ(f.t_ns, 1'700'000'000'123'456'789);
  EXPECT_FALSE(sut.take(f)) << "taken once";
}

TEST(PoseMailbox, AGripperFlagNotGivenKeepsTheOlderOne) {
  PoseMailbox sut(4);
  sut.put(sample("g", 0, 1), 0);
  sut.put(sample("g", 1, -1), 0);
  sut.publish();
  PoseFrame f;
  ASSERT_TRUE(sut.take(f));
  EXPECT_EQ(f.samples[0].closed, 1);
}

TEST(PoseMailbox, WhileTheConsumerHoldsABufferTheProducerKeepsMerging) {
  PoseMailbox sut(4);
  sut.put(sample("a", 1), 0);
  ASSERT_TRUE(sut.publish());
  sut.put(sample("b", 2), 0);
  EXPECT_FALSE(sut.publish()) << "the first hand-over is not taken yet";
  sut.put(sample("b", 3), 0);
  PoseFrame f;
  ASSERT_TRUE(sut.take(f));
  EXPECT_EQ(f.samples.size(), 1u);
  ASSERT_TRUE(sut.publish());
  ASSERT_TRUE(sut.take(f));
  ASSERT_EQ(f.samples.size(), 1u);
  EXPECT_EQ(f.samples[0].id, "b");
  EXPECT_EQ(f.samples[0].position[0], 3);
}

TEST(PoseMailbox, MoreObjectsThanCapacityAreRefusedAndCounted) {
  PoseMailbox sut(2);
  EXPECT_TRUE(sut.put(sample("a", 0), 0));
  EXPECT_TRUE(sut.put(sample("b", 0), 0));
  EXPECT_FALSE(sut.put(sample("c", 0), 0));
  EXPECT_TRUE(sut.put(sample("a", 1), 0)) << "a known object still updates";
  EXPECT_EQ(sut.refused(), 1u);
  const std::string long_id(100, 'x');
  EXPECT_FALSE(sut.put(sample(long_id, 0), 0));
}

TEST(PoseMailbox, ARemovalDropsThePendingPoseAndRidesTheHandOver) {
  PoseMailbox sut(4);
  sut.put(sample("a", 1), 5);
  sut.put(sample("b", 2), 5);
  EXPECT_TRUE(sut.remove("a"));
  EXPECT_TRUE(sut.remove("a")) << "twice is once";
  EXPECT_TRUE(sut.remove("z")) << "an id with no pose pending leaves too";
  ASSERT_TRUE(sut.publish());
  PoseFrame f;
  ASSERT_TRUE(sut.take(f));
  ASSERT_EQ(f.samples.size(), 1u);
  EXPECT_EQ(f.samples[0].id, "b");
  EXPECT_EQ(f.samples[0].position[0], 2);
  ASSERT_EQ(f.removed.size(), 2u);
  EXPECT_EQ(f.removed[0], "a");
  EXPECT_EQ(f.removed[1], "z");
  // A pose after the removal brings the object back (the engine takes the
  // removals first); removals alone are handed over, at the newest pose time.
  sut.remove("b");
  sut.put(sample("b", 7), 9);
  ASSERT_TRUE(sut.publish());
  ASSERT_TRUE(sut.take(f));
  ASSERT_EQ(f.samples.size(), 1u);
  EXPECT_EQ(f.samples[0].position[0], 7);
  ASSERT_EQ(f.removed.size(), 1u);
  sut.remove("b");
  ASSERT_TRUE(sut.publish());
  ASSERT_TRUE(sut.take(f));
  EXPECT_TRUE(f.samples.empty());
  EXPECT_EQ(f.removed.size(), 1u);
  EXPECT_EQ(f.t_ns, 9);
}

// Removing samples out of the middle of the merge buffer keeps every other
// object's newest pose reachable: the open-addressing index is repaired.
TEST(PoseMailbox, ManyRemovalsKeepTheIndexRight) {
  constexpr int kN = 500;
  PoseMailbox sut(kN);
  std::vector<std::string> ids;
  for (int i = 0; i < kN; ++i) ids.push_back("obj_" + std::to_string(i));
  for (int i = 0; i < kN; ++i) sut.put(sample(ids[i], i), 0);
  for (int i = 0; i < kN; i += 3) sut.remove(ids[i]);
  for (int i = 0; i < kN; ++i) sut.put(sample(ids[i], i + 1000), 0);  // updates, or back as new
  ASSERT_TRUE(sut.publish());
  PoseFrame f;
  ASSERT_TRUE(sut.take(f));
  ASSERT_EQ(f.samples.size(), static_cast<std::size_t>(kN)) << "each id once";
  std::map<std::string, double> x;
  for (const PoseSample& s : f.samples) x[std::string(s.id)] = s.position[0];
  ASSERT_EQ(x.size(), static_cast<std::size_t>(kN));
  for (int i = 0; i < kN; ++i) EXPECT_EQ(x[ids[i]], i + 1000) << ids[i];
  EXPECT_EQ(f.removed.size(), static_cast<std::size_t>((kN + 2) / 3));
}

// Two threads hammer it: the consumer only ever sees, per object, positions
// that increase (nothing older after newer), and the last one arrives.
TEST(PoseMailbox, ConcurrentProducerAndConsumerSeeOrderedFreshData) {
  constexpr int kFrames = 200000;
  PoseMailbox sut(8);
  std::atomic<bool> done{false};
  std::thread producer([&] {
    const char* ids[] = {"a", "b", "c"};
    bool flushed = false;
    for (int k = 1; k <= kFrames; ++k) {
      sut.put(sample(ids[k % 3], k), k);
      flushed = sut.publish();
    }
    while (!flushed) {
      std::this_thread::yield();
      flushed = sut.publish();
    }
    done.store(true);
  });
  std::map<std::string, double> seen;
  bool ordered = true;
  PoseFrame f;
  auto consume = [&] {
    for (const PoseSample& s : f.samples) {
      auto& last = seen[std::string(s.id)];
      ordered = ordered && s.position[0] > last;
      last = s.position[0];
    }
  };
  while (!done.load()) {
    if (sut.take(f)) consume();
  }
  while (sut.take(f)) consume();
  producer.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(seen["a"] + seen["b"] + seen["c"], 3.0 * kFrames - 3) << "the newest of each object arrived";
}

TEST(SpscRing, FullDropsAndCountsNeverBlocks) {
  SpscRing<int> sut(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(sut.push(i));
  EXPECT_EQ(sut.free_slots(), 0u);
  EXPECT_FALSE(sut.push(99));
  EXPECT_EQ(sut.dropped(), 1u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(sut.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(sut.pop(v));
}

TEST(SpscRing, ConcurrentPushPopKeepsOrder) {
  SpscRing<std::uint64_t> sut(64);
  constexpr std::uint64_t kItems = 500000;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kItems;) {
      if (sut.push(i)) ++i;
    }
  });
  std::uint64_t expected = 1, v = 0;
  while (expected <= kItems) {
    if (sut.pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    }
  }
  producer.join();
}

}  // namespace
}  // namespace sg::rt
