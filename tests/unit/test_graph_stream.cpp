// The graph-stream protocol (sg/dds/graph_stream.hpp), both ends driven
// directly: what sgd publishes, through a channel that loses and reorders,
// is what a follower shows.

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "sg/dds/graph_stream.hpp"

namespace sg::dds {
namespace {

using Record = GraphFollower::Record;
using Clock = GraphFollower::Clock;
using Set = std::set<io::NamedTriplet>;

io::NamedTriplet fact(int s, int o) { return {"obj_" + std::to_string(s), "rel", "obj_" + std::to_string(o)}; }

// One sgd: its graph, its publisher, and what it wrote.
struct Sgd {
  explicit Sgd(std::uint64_t run) : publisher(run) {}
  GraphPublisher publisher;
  Set graph;
  std::uint64_t cycle = 0;

  GraphSnapshot snapshot() { return publisher.snapshot({graph.begin(), graph.end()}); }
  std::optional<GraphEvent> change(const std::vector<io::NamedTriplet>& add, const std::vector<io::NamedTriplet>& del) {
    for (const auto& t : del) graph.erase(t);
    for (const auto& t : add) graph.insert(t);
    ++cycle;
    return publisher.end_cycle(cycle, static_cast<std::int64_t>(cycle) * 10'000'000, add, del);
  }
};

Set shown(const GraphFollower& f) {
  const auto g = f.graph();
  return {g.begin(), g.end()};
}

const auto kAlways = [](GraphFollower::WriterId) { return true; };

TEST(GraphStream, EventsInOrderAreShownOneByOneAfterTheFirstGraph) {
  Sgd sgd(7);
  GraphFollower f;
  const auto t0 = Clock::now();
  f.take(sgd.snapshot(), 1, t0);  // event 0: sgd is up
  auto records = f.poll(t0, kAlways);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].kind, Record::Kind::kGraph);
  EXPECT_EQ(records[0].why, Record::Why::kFirst);
  for (int i = 0; i < 5; ++i) {
    f.take(*sgd.change({fact(i, i + 1)}, {}), 1, t0);
    f.take(sgd.snapshot(), 1, t0);
    records = f.poll(t0, kAlways);
    ASSERT_EQ(records.size(), 1u) << i;
    EXPECT_EQ(records[0].kind, Record::Kind::kChanges);
    EXPECT_EQ(records[0].event_number, static_cast<std::uint64_t>(i + 1));
  }
  EXPECT_EQ(shown(f), sgd.graph);
}

TEST(GraphStream, ALostEventIsHealedFromTheSnapshot) {
  Sgd sgd(7);
  GraphFollower f;
  const auto t0 = Clock::now();
  f.take(sgd.snapshot(), 1, t0);
  f.poll(t0, kAlways);
  (void)sgd.change({fact(1, 2)}, {});  // lost on the way
  f.take(*sgd.change({fact(2, 3)}, {}), 1, t0);
  f.take(sgd.snapshot(), 1, t0);
  EXPECT_TRUE(f.poll(t0, kAlways).empty()) << "event 1 may still come";
  const auto later = f.poll(t0 + GraphFollower::kCoveredGapWait, kAlways);
  ASSERT_EQ(later.size(), 1u);
  EXPECT_EQ(later[0].kind, Record::Kind::kGraph);
  EXPECT_EQ(later[0].why, Record::Why::kGap);
  EXPECT_EQ(shown(f), sgd.graph);
}

TEST(GraphStream, AHealingGraphSaysWhatItAddsAndRemoves) {
  Sgd sgd(7);
  GraphFollower f;
  const auto t0 = Clock::now();
  f.take(*sgd.change({fact(1, 2), fact(3, 4)}, {}), 1, t0);
  f.take(sgd.snapshot(), 1, t0);
  const auto first = f.poll(t0, kAlways);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_TRUE(first[0].added.empty() && first[0].removed.empty()) << "the first graph is no change";
  (void)sgd.change({fact(5, 6)}, {fact(1, 2)});  // lost
  f.take(*sgd.change({fact(7, 8)}, {}), 1, t0);
  f.take(sgd.snapshot(), 1, t0);
  EXPECT_TRUE(f.poll(t0, kAlways).empty()) << "event 2 may still come";
  const auto healed = f.poll(t0 + GraphFollower::kCoveredGapWait, kAlways);
  ASSERT_EQ(healed.size(), 1u);
  ASSERT_EQ(healed[0].kind, Record::Kind::kGraph);
  EXPECT_EQ(Set(healed[0].added.begin(), healed[0].added.end()), (Set{fact(5, 6), fact(7, 8)}));
  EXPECT_EQ(Set(healed[0].removed.begin(), healed[0].removed.end()), (Set{fact(1, 2)}));
}

TEST(GraphStream, ASnapshotAheadOfItsEventIsNoGap) {
  Sgd sgd(7);
  GraphFollower f;
  const auto t0 = Clock::now();
  f.take(sgd.snapshot(), 1, t0);
  f.poll(t0, kAlways);
  const GraphEvent ev = *sgd.change({fact(1, 2)}, {});
  f.take(sgd.snapshot(), 1, t0);  // the graph topic was faster
  EXPECT_TRUE(f.poll(t0, kAlways).empty());
  f.take(ev, 1, t0 + std::chrono::milliseconds(5));
  const auto records = f.poll(t0 + std::chrono::milliseconds(5), kAlways);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].kind, Record::Kind::kChanges);
}

TEST(GraphStream, AResetSkipsANumberAndTheFollowerHealsFromTheSnapshot) {
  Sgd sgd(7);
  GraphFollower f;
  const auto t0 = Clock::now();
  f.take(sgd.snapshot(), 1, t0);
  f.poll(t0, kAlways);
  f.take(*sgd.change({fact(1, 2)}, {}), 1, t0);
  f.poll(t0, kAlways);
  // The cycle thread dropped changes: sgd starts over from the whole graph.
  sgd.publisher.reset();
  sgd.graph = {fact(5, 6), fact(6, 7)};
  EXPECT_FALSE(sgd.publisher.end_cycle(9, 90, {}, {}).has_value()) << "the rebuild is not an event";
  ASSERT_TRUE(sgd.publisher.snapshot_due());
  f.take(sgd.snapshot(), 1, t0);
  f.take(*sgd.change({fact(7, 8)}, {}), 1, t0);
  EXPECT_TRUE(f.poll(t0, kAlways).empty()) << "event 2 might still come";
  const auto records = f.poll(t0 + GraphFollower::kCoveredGapWait, kAlways);
  ASSERT_FALSE(records.empty());
  EXPECT_EQ(records[0].why, Record::Why::kGap);
  EXPECT_EQ(shown(f), sgd.graph);
}

TEST(GraphStream, ANewRunIsFollowedOnlyOnceTheOldOneIsGone) {
  Sgd first(1), second(2);
  GraphFollower f;
  const auto t0 = Clock::now();
  bool first_alive = true;
  auto alive = [&](GraphFollower::WriterId w) { return w == 10 ? first_alive : true; };
  f.take(first.snapshot(), 10, t0);
  f.take(*first.change({fact(1, 2)}, {}), 10, t0);
  f.poll(t0, alive);
  // Another sgd for the same cell starts: its numbers coincide.
  f.take(second.snapshot(), 20, t0);
  f.take(*second.change({fact(8, 9)}, {}), 20, t0);
  EXPECT_TRUE(f.poll(t0, alive).empty()) << "never interleaved with the run followed";
  EXPECT_EQ(f.run_id(), 1u);
  EXPECT_EQ(f.other_runs().count(2), 1u);
  // The first one dies; the second is followed from its snapshot on.
  first_alive = false;
  f.take(second.snapshot(), 20, t0);
  const auto records = f.poll(t0, alive);
  ASSERT_FALSE(records.empty());
  EXPECT_EQ(records[0].why, Record::Why::kNewRun);
  EXPECT_EQ(f.run_id(), 2u);
  EXPECT_EQ(shown(f), second.graph);
  // A late event of the old run changes nothing.
  f.take(*first.change({fact(3, 4)}, {}), 10, t0);
  EXPECT_TRUE(f.poll(t0 + GraphFollower::kGapWait, alive).empty());
  EXPECT_EQ(shown(f), second.graph);
}

TEST(GraphStream, AtStartTheLiveRunIsFollowed) {
  Sgd dead(1), live(2);
  GraphFollower f;
  const auto t0 = Clock::now();
  f.take(dead.snapshot(), 10, t0);
  f.take(live.snapshot(), 20, t0);
  const auto records = f.poll(t0, [](GraphFollower::WriterId w) { return w == 20; });
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].run_id, 2u);
}

// Property: over random graphs and a channel that loses and reorders events
// and snapshots, the follower always ends, once the channel is quiet, with
// the publisher's graph, and its records never go back in event number.
TEST(GraphStream, ALossyReorderingChannelEndsInThePublishersGraph) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 200; ++trial) {
    Sgd sgd(static_cast<std::uint64_t>(trial + 1));
    GraphFollower f;
    auto now = Clock::now();
    std::vector<std::pair<bool, std::variant<GraphSnapshot, GraphEvent>>> in_flight;
    std::uint64_t last_shown = 0;
    auto deliver = [&](bool all) {
      std::shuffle(in_flight.begin(), in_flight.end(), rng);
      while (!in_flight.empty() && (all || rng() % 2 == 0)) {
        auto item = std::move(in_flight.back());
        in_flight.pop_back();
        if (auto* s = std::get_if<GraphSnapshot>(&item.second)) f.take(std::move(*s), 1, now);
        if (auto* e = std::get_if<GraphEvent>(&item.second)) f.take(std::move(*e), 1, now);
      }
      for (const Record& r : f.poll(now, kAlways)) {
        if (r.kind == Record::Kind::kChanges) {
          EXPECT_EQ(r.event_number, last_shown + 1) << "trial " << trial;
        }
        last_shown = r.event_number;
      }
    };
    in_flight.push_back({true, sgd.snapshot()});
    for (int cycle = 0; cycle < 30; ++cycle) {
      std::vector<io::NamedTriplet> add, del;
      for (int k = 0; k < 3; ++k) {
        const io::NamedTriplet t = fact(static_cast<int>(rng() % 6), static_cast<int>(rng() % 6));
        if (sgd.graph.count(t) != 0 && std::find(del.begin(), del.end(), t) == del.end()) {
          del.push_back(t);
        } else if (sgd.graph.count(t) == 0 && std::find(add.begin(), add.end(), t) == add.end()) {
          add.push_back(t);
        }
      }
      if (rng() % 10 == 0) sgd.publisher.reset();
      if (auto ev = sgd.change(add, del); ev && rng() % 5 != 0) in_flight.push_back({false, std::move(*ev)});
      if (sgd.publisher.snapshot_due() && rng() % 4 != 0) in_flight.push_back({true, sgd.snapshot()});
      now += std::chrono::milliseconds(rng() % 300);
      deliver(false);
    }
    // sgd publishes a snapshot after every change, so the last one is never
    // lost for good: a reliable transient-local topic delivers the newest.
    in_flight.push_back({true, sgd.snapshot()});
    deliver(true);
    now += GraphFollower::kGapWait;
    deliver(true);
    EXPECT_EQ(shown(f), sgd.graph) << "trial " << trial;
  }
}

}  // namespace
}  // namespace sg::dds
