// Faults and overload of the live chain (issue 6, "Faults"), in separate
// processes as a cell runs them: each process killed with SIGKILL mid-scenario
// and restarted — the pose source, sgd, a subscriber — and sgd overloaded:
// poses ten times faster than its cycle, more objects than capacity.objects,
// a triplet pool that fills. What a killed *and restarted-after-the-scenario*
// sgd does is AKilledAndRestartedSgdPublishesACorrectGraphAgain in
// test_service.cpp; here sgd is killed while the scene changes.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <thread>

#include "sg/dds/dds_edge.hpp"
#include "thesis_states.hpp"

namespace sg::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kDds = std::string(SG_SOURCE_CONFIG_DIR) + "/dds/loopback.xml";

std::string cell_for(const std::string& test) { return "f_" + test + "_" + std::to_string(getpid()); }

std::string sgd_command(const std::string& cell, const std::string& config = "") {
  return bin("sgd") + " --cell " + cell + " --dds-config " + shell_quoted(kDds) +
         (config.empty() ? "" : " --config " + shell_quoted(config));
}
std::string echo_command(const std::string& cell, double timeout_s) {
  return bin("sg") + " echo --format json --cell " + cell + " --timeout " + std::to_string(timeout_s) +
         " --dds-config " + shell_quoted(kDds);
}
std::string publish_command(const std::string& scenario, const std::string& cell, double speed) {
  return bin("sg-sim") + " --scenario " + shell_quoted(scenario_path(scenario)) + " --publish --cell " + cell +
         " --speed " + std::to_string(speed) + " --dds-config " + shell_quoted(kDds);
}

Graph last_graph(const Evaluation& e) { return e.graphs.empty() ? Graph{} : e.graphs.back().second; }

std::string fact_of(const io::NamedTriplet& t) {
  return t.subject == t.object ? t.subject + " " + t.relation : t.subject + " " + t.relation + " " + t.object;
}
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The thesis cell with some of its lines replaced, written to a temp dir.
std::string cell_config(const TempDir& dir, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = shipped_thesis_text();
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::filesystem::path file = dir / "cell.toml";
  std::ofstream(file) << text;
  return file.string();
}

// The participant of a cell, one at a time: Cyclone takes one domain config
// a process, and a participant reads and writes the topics of one cell. Each
// test has a cell of its own; its watchers and writers (which delete their
// own readers and writers) are gone before the next test asks for another.
dds::Participant& participant(const std::string& cell) {
  static std::optional<dds::Participant> p;
  if (!p || p->cell() != cell) {
    p.reset();  // its domain first: the new one takes the same config
    Expected<dds::Participant> made = dds::Participant::create(std::filesystem::path(kDds), cell);
    if (!made) {
      ADD_FAILURE() << made.error().message;
      std::abort();
    }
    p.emplace(std::move(made.value()));
  }
  return *p;
}

// sgd's status of one cell, as a DDS reader in this process sees it.
class StatusWatch {
 public:
  explicit StatusWatch(const std::string& cell) : reader_(*participant(cell).reader(dds::Topic::kStatus)) {}
  ~StatusWatch() { dds_delete(reader_); }
  StatusWatch(const StatusWatch&) = delete;
  StatusWatch& operator=(const StatusWatch&) = delete;
  // Takes what came; true if at least one new sample of the cell did.
  bool poll() {
    bool fresh = false;
    dds::take_each<sg_msgs_msg_dds__Status_>(reader_, [&](const sg_msgs_msg_dds__Status_& st) {
      last = st;
      // The loaned sample's storage goes back to Cyclone: keep no pointer
      // into it.
      last.header_.frame_id_ = nullptr;
      last.input_errors_by_reason_ = {};
      last.sources_ = {};
      last.stale_objects_ = {};
      stale.assign(st.stale_objects_._buffer, st.stale_objects_._buffer + st.stale_objects_._length);
      std::sort(stale.begin(), stale.end());
      ++samples;
      fresh = true;
    });
    return fresh;
  }
  // Waits for the next sample (status comes once a second).
  bool next(std::chrono::milliseconds timeout = 5s) {
    return eventually([&] { return poll(); }, timeout);
  }
  sg_msgs_msg_dds__Status_ last{};
  std::vector<std::string> stale;
  int samples = 0;

 private:
  dds_entity_t reader_ = 0;
};

// Every event and snapshot sgd publishes for a cell, from a raw DDS reader
// (keep-all), with the graph they add up to.
class GraphWatch {
 public:
  struct Event {
    std::uint64_t number = 0, cycle = 0;
    std::vector<io::NamedTriplet> added, removed;
  };
  struct Snapshot {
    std::uint64_t event_number = 0, cycle = 0;
    Graph graph;
  };
  explicit GraphWatch(const std::string& cell)
      : events_(*participant(cell).reader(dds::Topic::kEvents, dds::Participant::kKeepAll)),
        graph_(*participant(cell).reader(dds::Topic::kSceneGraph)) {}
  ~GraphWatch() {
    dds_delete(events_);
    dds_delete(graph_);
  }
  GraphWatch(const GraphWatch&) = delete;
  GraphWatch& operator=(const GraphWatch&) = delete;
  void poll() {
    dds::take_each<sg_msgs_msg_dds__SceneGraphEvent_>(events_, [&](const sg_msgs_msg_dds__SceneGraphEvent_& m) {
      events.push_back({m.event_number_, m.cycle_, dds::to_triplets(m.added_), dds::to_triplets(m.removed_)});
    });
    dds::take_each<sg_msgs_msg_dds__SceneGraph_>(graph_, [&](const sg_msgs_msg_dds__SceneGraph_& m) {
      Snapshot s{m.event_number_, m.cycle_, {}};
      for (const auto& t : dds::to_triplets(m.triplets_)) s.graph.insert(fact_of(t));
      snapshots.push_back(std::move(s));
    });
  }
  // The graph after events 1..n (the first sgd's numbering).
  Graph graph_after(std::uint64_t n) const {
    Graph g;
    for (const Event& e : events) {
      if (e.number > n) break;
      for (const auto& t : e.removed) g.erase(fact_of(t));
      for (const auto& t : e.added) g.insert(fact_of(t));
    }
    return g;
  }
  Graph current() {
    poll();
    return snapshots.empty() ? Graph{} : snapshots.back().graph;
  }
  std::vector<Event> events;
  std::vector<Snapshot> snapshots;

 private:
  dds_entity_t events_ = 0, graph_ = 0;
};

// A pose source in this process: a raw writer of rt/sg/<cell>/poses.
class PoseWriter {
 public:
  explicit PoseWriter(const std::string& cell) : writer_(*participant(cell).writer(dds::Topic::kPoses)) {}
  ~PoseWriter() { dds_delete(writer_); }
  PoseWriter(const PoseWriter&) = delete;
  PoseWriter& operator=(const PoseWriter&) = delete;
  bool wait_for_sgd() { return dds::wait_for_reader(writer_, 15s); }
  void send(const io::LogFrame& frame) {
    ASSERT_TRUE(msg_.fill("test_faults", ++sequence_, frame));
    dds_write(writer_, &msg_.sample());
  }
  std::uint64_t sent() const { return sequence_; }

 private:
  dds_entity_t writer_ = 0;
  dds::PoseArrayMessage msg_;
  std::uint64_t sequence_ = 0;
};

io::LogObject cube(const std::string& id, double x, double z) { return {id, "cube", {x, 0, z}, {0, 0, 0, 1}, -1}; }
io::LogObject open_gripper() { return {"gripper_1", "gripper", {0.25, 0, 0.3}, {0, 0, 0, 1}, 0}; }

// The static tower of config/scenarios/static_tower.toml.
const Graph kTower = state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_3 stacked",
                            "cube_3 on_top_of cube_2", "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1",
                            "cube_1 upright", "cube_1 blocked"});
std::vector<io::LogObject> tower() {
  return {open_gripper(), cube("cube_1", 0, 0.025), cube("cube_2", 0, 0.075), cube("cube_3", 0, 0.125)};
}

// ---------------------------------------------------------------------------
// SIGKILL, each process in turn

// The pose source dies mid-scenario: within stale_after_ms (1 s in the thesis
// cell) plus one status period (1 s) sgd reports all its objects stale, and
// not before stale_after_ms; a restarted source makes them fresh again and
// the graph right.
TEST(Faults, AKilledPoseSourceIsReportedStaleAndARestartedOneHeals) {
  const std::string cell = cell_for("source");
  StatusWatch status(cell);
  Background sgd(sgd_command(cell));
  auto source = std::make_unique<Background>(publish_command("thesis_test1_stacking.toml", cell, 1));
  // Running: all four objects known and fresh.
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.last.objects_ == 4 && status.last.frames_received_ > 100 && status.stale.empty();
      },
      15s))
      << "objects " << status.last.objects_ << ", frames " << status.last.frames_received_ << "\n" << sgd.err()
      << source->err();
  source->signal(SIGKILL);
  const auto killed = Clock::now();
  ASSERT_EQ(source->wait_exit(2s), 128 + SIGKILL);
  const std::vector<std::string> all = {"cone_1", "cube_1", "cube_2", "gripper_1"};
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.stale == all;
      },
      6s))
      << "stale: " << status.stale.size();
  const double after = seconds(Clock::now() - killed);
  // stale_after_ms = 1000, status once a second, 1 s margin for a loaded host.
  EXPECT_LE(after, 1.0 + 1.0 + 1.0) << "reported stale " << after << " s after the kill";
  EXPECT_GE(after, 0.9) << "reported stale before stale_after_ms passed";

  // Restart the source: the same scenario from its start (sgd keeps its
  // objects; the gripper jumps back to its first pose).
  source = std::make_unique<Background>(publish_command("thesis_test1_stacking.toml", cell, 5));
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.stale.empty();
      },
      10s))
      << "still stale after the restart";
  ASSERT_EQ(source->wait_exit(30s), 0) << source->err();
  const ProcessResult now = run(echo_command(cell, 1));
  EXPECT_EQ(last_graph(graphs_of_records(now.out)), kTest1.back()) << now.out;
  EXPECT_TRUE(sgd.running()) << sgd.err();
}

// sgd dies mid-scenario, with the gripper holding cube_1 (docs/SEMANTICS.md "Acceptance" test 1,
// state 2), and is restarted at once while the source goes on: the restarted
// sgd builds the graph from the poses and follows the rest of the scenario
// (states 4 to 7); a subscriber that stayed through the restart heals (its
// stream stays consistent and ends on the end state), and a new one gets it.
TEST(Faults, SgdKilledMidScenarioRestartsAndSubscribersHeal) {
  const std::string cell = cell_for("sgd");
  auto sgd = std::make_unique<Background>(sgd_command(cell));
  Background watcher(echo_command(cell, 6));
  ASSERT_TRUE(eventually([&] { return !watcher.out().empty(); }, 15s)) << watcher.err();
  Background source(publish_command("thesis_test1_stacking.toml", cell, 2));  // 29 s at 2x
  ASSERT_TRUE(eventually([&] { return last_graph(graphs_of_records(watcher.out())) == kTest1[1]; }, 20s))
      << watcher.out() << source.err();
  sgd->signal(SIGKILL);
  ASSERT_EQ(sgd->wait_exit(2s), 128 + SIGKILL);
  const std::size_t lines_before = graphs_of_records(watcher.out()).graphs.size();
  sgd = std::make_unique<Background>(sgd_command(cell));
  ASSERT_EQ(source.wait_exit(30s), 0) << source.err();
  ASSERT_TRUE(watcher.wait_exit(15s).has_value()) << "sg echo did not go quiet";

  // The watcher: the first sgd's stream, then the restarted one's snapshot
  // (a whole-graph record), then its changes — passing through states 4..7.
  const std::string out = watcher.out();
  std::istringstream lines(out);
  std::string line;
  std::size_t n = 0, whole = 0;
  while (std::getline(lines, line)) {
    if (++n > lines_before && line.find("\"triplets\"") != std::string::npos) ++whole;
  }
  EXPECT_GE(whole, 1u) << "no snapshot from the restarted sgd:\n" << out;
  const Evaluation e = graphs_of_records(out);
  Evaluation after;
  after.graphs.assign(e.graphs.begin() + static_cast<std::ptrdiff_t>(lines_before), e.graphs.end());
  expect_passes_through(after, {kTest1.begin() + 3, kTest1.end()});
  EXPECT_EQ(last_graph(e), kTest1.back()) << out << "\nthe restarted sgd said:\n" << sgd->err();
  const ProcessResult fresh = run(echo_command(cell, 1));
  EXPECT_EQ(last_graph(graphs_of_records(fresh.out)), kTest1.back()) << fresh.out;
  EXPECT_NE(sgd->err().find("listening"), std::string::npos) << sgd->err();
}

// A subscriber dies mid-scenario and is restarted: its first record is the
// current graph (the transient-local snapshot, at once), then one change
// record for every event sgd published after that snapshot's event_number,
// in order and none missing — checked against a raw reader of
// rt/sg/scene_graph_events that ran throughout (numbers 1, 2, 3, ... exactly).
TEST(Faults, ARestartedSubscriberGetsTheCurrentGraphThenEveryEvent) {
  const std::string cell = cell_for("subscriber");
  GraphWatch ref(cell);
  Background sgd(sgd_command(cell));
  ASSERT_TRUE(eventually([&] { ref.poll(); return !ref.snapshots.empty(); }, 15s)) << sgd.err();
  auto echo = std::make_unique<Background>(echo_command(cell, 30));
  ASSERT_TRUE(eventually([&] { return !echo->out().empty(); }, 15s)) << echo->err();
  Background source(publish_command("thesis_test1_stacking.toml", cell, 3));  // ~10 s
  // Mid-scenario: after the first stack (state 3 or later).
  ASSERT_TRUE(eventually([&] { return ref.current().count("cube_1 on_top_of cube_2") > 0; }, 20s));
  echo->signal(SIGKILL);
  ASSERT_EQ(echo->wait_exit(2s), 128 + SIGKILL);
  const auto restarted = Clock::now();
  echo = std::make_unique<Background>(echo_command(cell, 3));
  ASSERT_TRUE(eventually([&] { return !echo->out().empty(); }, 5s)) << "no snapshot at once: " << echo->err();
  const double first_record_s = seconds(Clock::now() - restarted);
  ASSERT_EQ(source.wait_exit(30s), 0) << source.err();
  ASSERT_TRUE(echo->wait_exit(15s).has_value());
  eventually([&] { ref.poll(); return false; }, 500ms);  // the last events

  // The reference: events numbered 1, 2, 3, ... without a gap.
  ASSERT_FALSE(ref.events.empty());
  for (std::size_t i = 0; i < ref.events.size(); ++i) ASSERT_EQ(ref.events[i].number, i + 1) << "at " << i;

  std::istringstream lines(echo->out());
  std::string line;
  std::vector<nlohmann::json> records;
  while (std::getline(lines, line)) records.push_back(nlohmann::json::parse(line));
  ASSERT_FALSE(records.empty());
  ASSERT_TRUE(records[0].contains("triplets")) << records[0];
  const std::uint64_t snapshot_cycle = records[0]["cycle"];
  std::uint64_t snapshot_number = 0;  // the event the snapshot stands after
  for (const auto& ev : ref.events) {
    if (ev.cycle == snapshot_cycle) snapshot_number = ev.number;
  }
  ASSERT_GT(snapshot_number, 0u) << "the snapshot of cycle " << snapshot_cycle << " is no event's";
  Graph snapshot;
  for (const auto& t : records[0]["triplets"]) snapshot.insert(to_fact(t));
  EXPECT_EQ(snapshot, ref.graph_after(snapshot_number));
  std::vector<std::uint64_t> echoed, published;
  for (std::size_t i = 1; i < records.size(); ++i) {
    EXPECT_FALSE(records[i].contains("triplets")) << "a heal (a gap) at record " << i << ": " << records[i];
    echoed.push_back(records[i]["cycle"]);
  }
  for (const auto& ev : ref.events) {
    if (ev.number > snapshot_number) published.push_back(ev.cycle);
  }
  EXPECT_FALSE(published.empty()) << "killed too late to prove anything";
  EXPECT_EQ(echoed, published) << "the restarted echo's change records are not the events after its snapshot";
  EXPECT_EQ(last_graph(graphs_of_records(echo->out())), kTest1.back());
  EXPECT_LT(first_record_s, 3.0);
}

// ---------------------------------------------------------------------------
// Overload

// Poses at 1 kHz into a 10 ms cycle: the mailbox keeps the newest pose of each
// object, so a cycle costs the same as at 100 Hz. Every frame is counted; no
// overrun comes of it; and the newest pose wins — frames alternate cube_3 on
// the tower / on the table 1 ms apart, and the last one (on the table) decides.
TEST(Overload, PosesTenTimesFasterThanTheCycle) {
  const std::string cell = cell_for("fast");
  StatusWatch status(cell);
  GraphWatch graph(cell);
  Background sgd(sgd_command(cell));
  PoseWriter source(cell);
  ASSERT_TRUE(source.wait_for_sgd());
  ASSERT_TRUE(status.next(15s));
  const auto before = status.last;
  std::vector<io::LogObject> on_tower = tower(), on_table = tower();
  on_table[3] = cube("cube_3", 0.3, 0.025);
  constexpr int kFrames = 3000;  // 3 s at 1 kHz
  auto next = Clock::now();
  for (int k = 0; k < kFrames; ++k) {
    source.send(io::LogFrame{k * std::int64_t{1'000'000}, k % 2 == 1 ? on_table : on_tower, 0});
    next += 1ms;
    std::this_thread::sleep_until(next);
  }
  const Graph expected = state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_2 upright",
                                "cube_2 graspable", "cube_2 stacked", "cube_2 on_top_of cube_1", "cube_1 upright",
                                "cube_1 blocked"});
  ASSERT_TRUE(eventually([&] { return graph.current() == expected; }, 5s)) << show(graph.current());
  // Counted: one status after the last frame has them all.
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.last.frames_received_ - before.frames_received_ >= source.sent() / 4 &&
               dds::from_stamp(status.last.header_.stamp_) > dds::from_stamp(before.header_.stamp_) + 3'500'000'000;
      },
      10s));
  const std::uint64_t received = status.last.frames_received_ - before.frames_received_;
  const std::uint64_t cycles = status.last.cycles_ - before.cycles_;
  const std::uint64_t overruns = status.last.overruns_ - before.overruns_;
  EXPECT_LE(received, source.sent());
  EXPECT_GE(received, source.sent() / 4) << "frames_received " << received << " of " << source.sent();
  // No overrun from the rate: step() stays far below the period — the rate
  // costs the cycle nothing. Missed periods are the host's: on a shared
  // 2-core machine running the rest of the suite and the static analysis
  // beside this test, the cycle thread (no SCHED_FIFO there) is woken late
  // now and then whatever the pose rate (seen: 6 in 391 cycles under CI's
  // load); they stay a small fraction of the cycles.
  EXPECT_LT(status.last.compute_p99_us_, 0.5 * status.last.period_us_);
  EXPECT_LE(overruns, std::max<std::uint64_t>(8, cycles / 25)) << overruns << " overruns in " << cycles << " cycles";
  EXPECT_EQ(status.last.input_errors_, 0u);
  std::cerr << "1 kHz into 10 ms: " << source.sent() << " sent, " << received << " received, " << cycles
            << " cycles, " << overruns << " overruns, step p99 " << status.last.compute_p99_us_ << " us\n";
}

// More objects than [capacity] objects = 8: the ones beyond it are refused,
// counted in input_errors and reported in sgd's log (ten objects in one
// frame, then a ninth object in a frame of its own) — and the eight within capacity keep
// exactly their facts (cube_8 would stand on cube_7: cube_7 stays graspable).
TEST(Overload, MoreObjectsThanCapacityAreRefusedAndTheRestStayCorrect) {
  const std::string cell = cell_for("objects");
  TempDir dir;
  const std::string config = cell_config(dir, {{"objects = 64", "objects = 8"}});
  StatusWatch status(cell);
  GraphWatch graph(cell);
  Background sgd(sgd_command(cell, config));
  PoseWriter source(cell);
  ASSERT_TRUE(source.wait_for_sgd()) << sgd.err();
  std::vector<io::LogObject> objects = {open_gripper(), cube("cube_1", 0, 0.025), cube("cube_2", 0, 0.075)};
  for (int i = 3; i <= 7; ++i) objects.push_back(cube("cube_" + std::to_string(i), 0.1 * i, 0.025));
  objects.push_back(cube("cube_8", 0.7, 0.075));  // on cube_7
  objects.push_back(cube("cube_9", 0.9, 0.025));
  Graph within = state({"gripper_1 open", "cube_1 upright", "cube_1 blocked", "cube_2 upright", "cube_2 graspable",
                        "cube_2 stacked", "cube_2 on_top_of cube_1"});
  for (int i = 3; i <= 7; ++i) {
    within.insert("cube_" + std::to_string(i) + " upright");
    within.insert("cube_" + std::to_string(i) + " graspable");
  }
  // Ten objects a frame, at 100 Hz for a second.
  for (int k = 0; k < 100; ++k) {
    source.send(io::LogFrame{k * std::int64_t{10'000'000}, objects, 0});
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(eventually([&] { return graph.current() == within; }, 5s)) << show(graph.current());
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.last.objects_ == 8 && status.last.input_errors_ >= 100;
      },
      5s))
      << "objects " << status.last.objects_ << ", input_errors " << status.last.input_errors_;
  EXPECT_NE(sgd.err().find("('cube_8'): more objects than the cell's capacity.objects (8)"), std::string::npos)
      << sgd.err();
  // A ninth object in a frame of its own (room in the mailbox): refused too.
  const std::uint64_t errors = status.last.input_errors_;
  for (int k = 0; k < 50; ++k) {
    source.send(io::LogFrame{std::int64_t{1'000'000'000} + k * std::int64_t{10'000'000}, {cube("cube_9", 0.9, 0.025)}, 0});
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.last.input_errors_ >= errors + 10;
      },
      5s));
  EXPECT_EQ(status.last.objects_, 8u);
  ASSERT_TRUE(eventually(
      [&] { return sgd.err().find("('cube_9'): more objects than the cell's capacity") != std::string::npos; }, 5s))
      << sgd.err();
  EXPECT_EQ(graph.current(), within);
  EXPECT_TRUE(sgd.running());
}

bool has(const Graph& g, const std::string& f) { return g.count(f) > 0; }

// The derived attributes (docs/SEMANTICS.md "Vocabulary") that are present must follow from the
// relations that are present.
void expect_derived_consistent(const Graph& g, const std::vector<std::string>& objects) {
  for (const std::string& x : objects) {
    bool under = false, over = false, held = false;
    for (const std::string& y : objects) {
      under |= has(g, y + " on_top_of " + x);
      over |= has(g, x + " on_top_of " + y);
      held |= has(g, y + " holding " + x);
    }
    if (has(g, x + " blocked")) {
      EXPECT_TRUE(under) << x << show(g);
    }
    if (has(g, x + " stacked")) {
      EXPECT_TRUE(over && !under) << x << show(g);
    }
    if (has(g, x + " graspable")) {
      EXPECT_TRUE(!under && !held) << x << show(g);
    }
    if (has(g, x + " held")) {
      EXPECT_TRUE(held) << x << show(g);
    }
  }
}

// A triplet pool that fills ([capacity] triplets = 6; the tower needs 10).
// What step() guarantees (core/src/engine/step.cpp, add()): an insert that
// finds the pool full is dropped and counted (pool_full), never grown, never
// undefined; a triplet in the pool was inserted because it held under the
// create thresholds and is pruned under the destroy ones, so every attribute
// and predicate in the graph is true; a derived attribute is computed from
// the pool, so the ones present follow from the relations present. Not
// guaranteed: completeness (a dropped triplet is tried again only when its
// objects change), nor that a derived attribute that would hold on the full
// graph is there.
TEST(Overload, AFullTripletPoolIsCountedAndWhatFitsIsTrue) {
  const std::string cell = cell_for("pool");
  TempDir dir;
  const std::string config = cell_config(dir, {{"triplets = 1024", "triplets = 6"}});
  StatusWatch status(cell);
  GraphWatch graph(cell);
  Background sgd(sgd_command(cell, config));
  Background echo(echo_command(cell, 2));
  PoseWriter source(cell);
  ASSERT_TRUE(source.wait_for_sgd()) << sgd.err();
  // The tower, still, with noise well inside the change thresholds' scale
  // and the destroy thresholds: a stream that keeps objects changing.
  std::vector<io::LogObject> objects = tower();
  for (int k = 0; k < 200; ++k) {
    for (std::size_t i = 0; i < objects.size(); ++i) objects[i].p[0] = tower()[i].p[0] + ((k + i) % 2 ? 0.002 : 0.0);
    source.send(io::LogFrame{k * std::int64_t{10'000'000}, objects, 0});
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.last.pool_used_ == 6 && status.last.pool_full_ > 0 && status.last.objects_ == 4;
      },
      5s))
      << "pool " << status.last.pool_used_ << "/" << status.last.pool_capacity_ << ", full " << status.last.pool_full_;
  EXPECT_EQ(status.last.pool_capacity_, 6u);
  const Graph g = graph.current();
  EXPECT_EQ(g.size(), 6u) << show(g);
  const std::set<std::string> derived = {"graspable", "held", "blocked", "stacked"};
  for (const std::string& f : g) {
    const std::string relation = f.substr(f.find(' ') + 1, f.find(' ', f.find(' ') + 1) - f.find(' ') - 1);
    if (!derived.count(relation)) {
      EXPECT_TRUE(kTower.count(f)) << "false: " << f << "\n" << show(g);
    }
  }
  expect_derived_consistent(g, {"gripper_1", "cube_1", "cube_2", "cube_3"});
  // The event stream a subscriber follows adds up to the same graph.
  ASSERT_TRUE(echo.wait_exit(15s).has_value());
  EXPECT_EQ(last_graph(graphs_of_records(echo.out())), g);
  EXPECT_TRUE(sgd.running());
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(1500ms), 0) << sgd.err();
}

// A plugin whose evaluate fails is named in sgd's status and on its stderr:
// the plugin, the relation, the object, the status; counted as plugin_errors.
TEST(Faults, APluginErrorIsNamedInTheStatus) {
  const std::string cell = cell_for("plugin_error");
  TempDir dir;
  const std::filesystem::path config = dir / "cell.toml";
  std::ofstream(config) << "[types.ball]\nshape = \"sphere\"\nradius_m = 0.03\n\n"
                        << "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n\n[plugins]\nsearch_path = [\""
                        << SG_TEST_PLUGIN_DIR << "\"]\n\n[[plugin]]\nname = \"fake_evaluate_error\"\n\n"
                        << "[tables.attributes]\nball = [\"round\"]\ncube = [\"round\"]\n";
  StatusWatch status(cell);
  Background sgd(sgd_command(cell, config.string()));
  PoseWriter source(cell);
  ASSERT_TRUE(source.wait_for_sgd()) << sgd.err();
  for (int k = 0; k < 30; ++k) {
    std::vector<io::LogObject> objects = {cube("cube_1", 0, 0.025)};
    if (k >= 10) objects.push_back({"ball_7", "ball", {0.2, 0, 0.03 + 0.01 * k}, {0, 0, 0, 1}, -1});
    source.send(io::LogFrame{k * std::int64_t{10'000'000}, objects, 0});
    std::this_thread::sleep_for(10ms);
  }
  const std::string says =
      "plugin 'fake_evaluate_error' (relation 'round') on ball_7: evaluate returned -3 (SG_ERR_STATE)";
  ASSERT_TRUE(eventually(
      [&] {
        status.poll();
        return status.last.plugin_errors_ > 0 && std::string(status.last.first_plugin_error_) == says;
      },
      5s))
      << status.last.plugin_errors_ << " plugin errors, first: '" << status.last.first_plugin_error_ << "'\n"
      << sgd.err();
  EXPECT_NE(sgd.err().find("sgd: plugin error: " + says), std::string::npos) << sgd.err();
  EXPECT_TRUE(sgd.running());
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(1500ms), 0) << sgd.err();
}

}  // namespace
}  // namespace sg::test
