// The service end to end over DDS, in separate processes, as a cell runs it:
// sgd, a pose source (sg-sim --publish), subscribers (sg echo).

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <thread>

#include "sg/dds/dds_edge.hpp"
#include "thesis_states.hpp"

namespace sg::test {
namespace {

const std::string kDds = std::string(SG_SOURCE_CONFIG_DIR) + "/dds/loopback.xml";

// A cell name of this test alone: parallel tests never share one.
std::string cell_for(const std::string& test) { return "t_" + test + "_" + std::to_string(getpid()); }

std::string sgd_command(const std::string& cell) {
  return bin("sgd") + " --cell " + cell + " --dds-config " + shell_quoted(kDds);
}
std::string echo_command(const std::string& cell, double timeout_s) {
  return bin("sg") + " echo --format json --cell " + cell + " --timeout " + std::to_string(timeout_s) +
         " --dds-config " + shell_quoted(kDds);
}
std::string publish_command(const std::string& scenario, const std::string& cell, double speed,
                            const std::string& sim_flags = "") {
  return bin("sg-sim") + " --scenario " + shell_quoted(scenario_path(scenario)) + " --publish --cell " + cell +
         " --speed " + std::to_string(speed) + " --dds-config " + shell_quoted(kDds) + " " + sim_flags;
}

// Starts sgd and waits until a subscriber sees its first (empty) graph.
void wait_until_serving(Background& echo) {
  ASSERT_TRUE(eventually([&] { return !echo.out().empty(); }, std::chrono::seconds(15)))
      << "no snapshot from sgd; echo said: " << echo.err();
}

Graph last_graph(const Evaluation& e) { return e.graphs.empty() ? Graph{} : e.graphs.back().second; }

void expect_thesis_over_dds(const std::string& scenario, const std::vector<Graph>& states, const std::string& name,
                            const std::string& sim_flags = "") {
  const std::string cell = cell_for(name);
  Background sgd(sgd_command(cell));
  Background echo(echo_command(cell, 3));
  wait_until_serving(echo);
  const ProcessResult sim = run(publish_command(scenario, cell, 5, sim_flags));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_TRUE(echo.wait_exit(std::chrono::seconds(20)).has_value()) << "sg echo did not go quiet";
  expect_passes_through(graphs_of_records(echo.out()), states);
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::milliseconds(1500)), 0) << sgd.err();
}

TEST(Service, Test1StackingOverDds) { expect_thesis_over_dds("thesis_test1_stacking.toml", kTest1, "test1"); }

// The physics backend publishes as the kinematic one does.
TEST(Service, Test1StackingOverDdsFromMujoco) {
  expect_thesis_over_dds("thesis_test1_stacking.toml", kTest1, "test1_mujoco", "--backend mujoco");
}

TEST(Service, Test2UnstackAndTiltOverDds) {
  expect_thesis_over_dds("thesis_test2_unstack_tilt.toml", kTest2, "test2");
}

TEST(Service, ALateSubscriberGetsTheCurrentGraphAtOnce) {
  const std::string cell = cell_for("late");
  Background sgd(sgd_command(cell));
  Background first(echo_command(cell, 2));
  wait_until_serving(first);
  ASSERT_EQ(run(publish_command("thesis_test1_stacking.toml", cell, 10)).exit_code, 0);
  first.wait_exit(std::chrono::seconds(10));
  // Joins after the scene was built: its first record is the whole, current graph.
  const ProcessResult late = run(echo_command(cell, 1));
  ASSERT_EQ(late.exit_code, 0) << late.err;
  const Evaluation e = graphs_of_records(late.out);
  ASSERT_EQ(e.graphs.size(), 1u) << late.out;
  EXPECT_EQ(e.graphs[0].second, kTest1.back());
  EXPECT_EQ(last_graph(graphs_of_records(first.out())), kTest1.back());
}

const Graph kTower = state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_3 stacked",
                            "cube_3 on_top_of cube_2", "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1",
                            "cube_1 upright", "cube_1 blocked"});

TEST(Service, AKilledAndRestartedSgdPublishesACorrectGraphAgain) {
  const std::string cell = cell_for("restart");
  auto sgd = std::make_unique<Background>(sgd_command(cell));
  Background watcher(echo_command(cell, 30));
  wait_until_serving(watcher);
  Background source(publish_command("static_tower.toml", cell, 1));  // 100 s of poses at 100 Hz
  ASSERT_TRUE(eventually([&] { return last_graph(graphs_of_records(watcher.out())) == kTower; }, std::chrono::seconds(15)))
      << watcher.out();
  sgd->signal(SIGKILL);
  sgd->wait_exit(std::chrono::seconds(2));
  sgd = std::make_unique<Background>(sgd_command(cell));
  // A subscriber that stayed through the restart starts over from the new
  // run's snapshot (a second whole-graph record: the new sgd's event numbers
  // may coincide with the old one's, its run_id does not) and sees the
  // tower again; so does a new one.
  auto whole_graphs = [&] {
    const std::string out = watcher.out();
    std::size_t n = 0;
    for (std::size_t at = out.find("\"triplets\""); at != std::string::npos; at = out.find("\"triplets\"", at + 1)) ++n;
    return n;
  };
  ASSERT_TRUE(eventually([&] { return whole_graphs() >= 2 && last_graph(graphs_of_records(watcher.out())) == kTower; },
                         std::chrono::seconds(30)))
      << watcher.out() << "\nthe restarted sgd said:\n" << sgd->err();
  const ProcessResult fresh = run(echo_command(cell, 1));
  EXPECT_EQ(last_graph(graphs_of_records(fresh.out)), kTower) << fresh.out;
}

TEST(Service, TwoCellsInOneDomainNeverMix) {
  const std::string a = cell_for("cell_a"), b = cell_for("cell_b");
  Background sgd_a(sgd_command(a)), sgd_b(sgd_command(b));
  Background echo_a(echo_command(a, 3)), echo_b(echo_command(b, 3));
  wait_until_serving(echo_a);
  wait_until_serving(echo_b);
  Background pub_a(publish_command("thesis_test1_stacking.toml", a, 10));
  Background pub_b(publish_command("late_arrival.toml", b, 10));
  ASSERT_EQ(pub_a.wait_exit(std::chrono::seconds(30)), 0) << pub_a.err();
  ASSERT_EQ(pub_b.wait_exit(std::chrono::seconds(30)), 0) << pub_b.err();
  echo_a.wait_exit(std::chrono::seconds(10));
  echo_b.wait_exit(std::chrono::seconds(10));
  EXPECT_EQ(last_graph(graphs_of_records(echo_a.out())), kTest1.back());
  EXPECT_EQ(last_graph(graphs_of_records(echo_b.out())),
            state({"gripper_1 open", "cube_1 upright", "cube_1 blocked", "cube_2 upright", "cube_2 graspable",
                   "cube_2 stacked", "cube_2 on_top_of cube_1"}));
}

// What a test-side pose source needs: a participant of the cell, its poses
// writer, a status reader.
struct Source {
  explicit Source(const std::string& cell) : participant(dds::Participant::create(std::filesystem::path(kDds), cell)) {
    if (!participant) throw std::runtime_error(participant.error().message);
    writer = *participant->writer(dds::Topic::kPoses, 1024);
    status = *participant->reader(dds::Topic::kStatus);
  }
  Expected<dds::Participant> participant;
  dds_entity_t writer = 0, status = 0;
};

// The newest status sample of sgd, copied out (the lists as vectors).
struct StatusSeen {
  bool any = false;
  std::uint64_t input_errors = 0, frames_received = 0, frames_lost = 0, cycles = 0, objects_retired = 0;
  std::uint64_t objects_removed = 0;
  std::uint32_t objects = 0, pool_capacity = 0;
  std::int32_t pid = 0;
  std::map<std::string, std::uint64_t> by_reason;
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> sources;  // frames, lost
  std::vector<std::string> stale;
  void read(dds_entity_t reader) {
    dds::take_each<sg_msgs_msg_dds__Status_>(reader, [&](const sg_msgs_msg_dds__Status_& s) {
      any = true;
      input_errors = s.input_errors_;
      frames_received = s.frames_received_;
      frames_lost = s.frames_lost_;
      cycles = s.cycles_;
      objects = s.objects_;
      objects_retired = s.objects_retired_;
      objects_removed = s.objects_removed_;
      pool_capacity = s.pool_capacity_;
      pid = s.pid_;
      by_reason.clear();
      for (std::uint32_t i = 0; i < s.input_errors_by_reason_._length; ++i) {
        by_reason[s.input_errors_by_reason_._buffer[i].reason_] = s.input_errors_by_reason_._buffer[i].count_;
      }
      sources.clear();
      for (std::uint32_t i = 0; i < s.sources_._length; ++i) {
        sources[s.sources_._buffer[i].name_] = {s.sources_._buffer[i].frames_, s.sources_._buffer[i].frames_lost_};
      }
      stale.assign(s.stale_objects_._buffer, s.stale_objects_._buffer + s.stale_objects_._length);
    });
  }
};

// Every class of bad input is refused, counted by its reason, and never
// reaches the graph; the valid objects of the same frames get through.
TEST(Service, InvalidSamplesAreCountedByReasonAndStaleObjectsReported) {
  const std::string cell = cell_for("bad_input");
  Background sgd(sgd_command(cell));
  Source src(cell);
  ASSERT_TRUE(dds::wait_for_reader(src.writer, std::chrono::seconds(15)));
  const double nan = std::nan("");
  io::LogFrame frame{0,
                     {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cube_2", "cube", {nan, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cube_3", "cube", {0.2, 0, 0.025}, {0, 0, 0, 0}, -1},
                      {"cube_4", "cube", {0.4, 0, 0.025}, {0, 0, 0, 3}, -1},
                      {"pyramid_1", "pyramid", {0.6, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cube_\xff", "cube", {0.8, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cube\x1b[31m", "cube", {1.0, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {std::string(100, 'c'), "cube", {1.2, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cone_1", "cone", {1.4, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cone_1", "cone", {1.6, 0, 0.025}, {0, 0, 0, 1}, -1}},
                     0};
  dds::PoseArrayMessage msg;
  StatusSeen status;
  // A source that streams: the frame again (time going on) until sgd has
  // counted it; then once with a stamp that goes back.
  std::uint64_t sequence = 0;
  ASSERT_TRUE(eventually(
      [&] {
        frame.t_ns += 10'000'000;
        if (!msg.fill("camera", ++sequence, frame)) return false;
        dds_write(src.writer, &msg.sample());
        status.read(src.status);
        return status.input_errors >= 9 && status.objects == 1;
      },
      std::chrono::seconds(15)))
      << "status: input_errors " << status.input_errors << ", objects " << status.objects;
  frame.t_ns -= 1'000'000'000;
  ASSERT_TRUE(msg.fill("camera", ++sequence, frame));
  dds_write(src.writer, &msg.sample());
  ASSERT_TRUE(eventually(
      [&] {
        status.read(src.status);
        return status.by_reason["stamp_backwards"] == 1;
      },
      std::chrono::seconds(5)));
  const std::uint64_t frames = status.sources["camera"].first;
  EXPECT_GT(frames, 0u);
  for (const char* reason : {"non_finite", "zero_quaternion", "unnormalised_quaternion", "unknown_type",
                             "id_too_long"}) {
    EXPECT_EQ(status.by_reason[reason], frames) << reason;
  }
  EXPECT_EQ(status.by_reason["not_printable_utf8"], 2 * frames);
  EXPECT_EQ(status.by_reason["duplicate_id"], 2 * frames) << "every copy";
  EXPECT_EQ(status.objects, 1u) << "only cube_1 is in the cell";
  EXPECT_EQ(status.pool_capacity, 1024u);
  // Then it falls silent: past the cell's 1 s, cube_1 is stale.
  ASSERT_TRUE(eventually(
      [&] {
        status.read(src.status);
        return status.stale == std::vector<std::string>{"cube_1"};
      },
      std::chrono::seconds(10)));
  // The graph never held a refused object.
  const ProcessResult echo = run(echo_command(cell, 0.5));
  ASSERT_EQ(echo.exit_code, 0) << echo.err;
  for (const char* absent : {"cube_2", "cube_3", "cube_4", "pyramid", "cone_1", "\\x"}) {
    EXPECT_EQ(echo.out.find(absent), std::string::npos) << absent << " in\n" << echo.out;
  }
  EXPECT_NE(echo.out.find("cube_1"), std::string::npos) << echo.out;
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::milliseconds(1500)), 0);
  const std::string log = sgd.err();
  EXPECT_NE(log.find("'cube_2'): non-finite number"), std::string::npos) << log;
  EXPECT_NE(log.find("'cube_3'): zero quaternion"), std::string::npos) << log;
  EXPECT_NE(log.find("'cube_4'): quaternion not of unit norm"), std::string::npos) << log;
  EXPECT_NE(log.find("unknown type 'pyramid'"), std::string::npos) << log;
  EXPECT_NE(log.find("'cube\\x1B[31m'): id or type not printable UTF-8"), std::string::npos) << log;
  EXPECT_EQ(log.find('\x1b'), std::string::npos) << "a control character reached the log";
}

// A real cell has several pose sources; a fast one must not hide a slow one.
// Three sources in one cell at 1 kHz, 100 Hz and 10 Hz: every frame of each
// is read (none lost, per source), and the slow ones' objects are there.
TEST(Service, ThreeSourcesAtOneKiloHertzOneHundredAndTenLoseNoFrame) {
  const std::string cell = cell_for("sources");
  Background sgd(sgd_command(cell));
  Source probe(cell);  // the status reader
  struct Rate {
    const char* source;
    const char* object;
    double x;
    int hz;
  };
  const Rate rates[] = {{"robot", "gripper_1", 0.0, 1000}, {"camera", "cube_1", 0.2, 100}, {"scanner", "cube_2", 0.4, 10}};
  constexpr double kSeconds = 2.0;
  std::vector<std::thread> threads;
  std::vector<std::uint64_t> sent(3, 0);
  std::vector<std::unique_ptr<Source>> sources;
  for (int i = 0; i < 3; ++i) {
    sources.push_back(std::make_unique<Source>(cell));
    ASSERT_TRUE(dds::wait_for_reader(sources.back()->writer, std::chrono::seconds(15)));
  }
  for (int i = 0; i < 3; ++i) {
    threads.emplace_back([&, i] {
      const Rate& r = rates[i];
      dds::PoseArrayMessage msg;
      const std::string type = std::string(r.object).rfind("gripper", 0) == 0 ? "gripper" : "cube";
      const auto period = std::chrono::nanoseconds(1'000'000'000 / r.hz);
      auto next = std::chrono::steady_clock::now();
      const int n = static_cast<int>(kSeconds * r.hz);
      for (int k = 1; k <= n; ++k) {
        io::LogFrame f{k * period.count(), {{r.object, type, {r.x, 0, 0.025}, {0, 0, 0, 1}, -1}}, 0};
        if (!msg.fill(r.source, static_cast<std::uint64_t>(k), f)) return;
        if (dds_write(sources[static_cast<std::size_t>(i)]->writer, &msg.sample()) == DDS_RETCODE_OK) ++sent[i];
        next += period;
        std::this_thread::sleep_until(next);
      }
    });
  }
  for (auto& th : threads) th.join();
  StatusSeen status;
  ASSERT_TRUE(eventually(
      [&] {
        status.read(probe.status);
        return status.sources["robot"].first == sent[0] && status.sources["camera"].first == sent[1] &&
               status.sources["scanner"].first == sent[2];
      },
      std::chrono::seconds(10)))
      << "taken: robot " << status.sources["robot"].first << "/" << sent[0] << ", camera "
      << status.sources["camera"].first << "/" << sent[1] << ", scanner " << status.sources["scanner"].first << "/"
      << sent[2];
  EXPECT_EQ(status.frames_lost, 0u);
  EXPECT_EQ(status.input_errors, 0u);
  EXPECT_EQ(status.objects, 3u) << "the slow sources' objects are in the cell";
  const ProcessResult echo = run(echo_command(cell, 0.5));
  EXPECT_NE(echo.out.find("cube_2"), std::string::npos) << echo.out;
}

// Objects leave: by the pose message's removed field, and, with
// retire_after_ms, when no pose of them came for that long; their triplets
// go, and junk that filled the cell frees it for a real object.
TEST(Service, ObjectsLeaveByRemovalAndByRetirement) {
  const std::string cell = cell_for("leave");
  std::string text = shipped_thesis_text();
  text.replace(text.find("stale_after_ms"), 0, "retire_after_ms = 800.0\n");
  TempDir dir;
  const auto config = dir.path() / "cell.toml";
  std::ofstream(config) << text;
  Background sgd(sgd_command(cell) + " --config " + shell_quoted(config));
  Source src(cell);
  ASSERT_TRUE(dds::wait_for_reader(src.writer, std::chrono::seconds(15)));
  dds::PoseArrayMessage msg;
  std::uint64_t seq = 0;
  auto send = [&](io::LogFrame f) {
    f.t_ns = static_cast<std::int64_t>(++seq) * 10'000'000;
    ASSERT_TRUE(msg.fill("camera", seq, f));
    dds_write(src.writer, &msg.sample());
  };
  // Junk: far more objects of a known type than the cell holds, once.
  io::LogFrame junk;
  for (int i = 0; i < 10000; ++i) junk.objects.push_back({"junk_" + std::to_string(i), "cube", {i * 0.1, 5, 0.025}, {0, 0, 0, 1}, -1});
  send(junk);
  StatusSeen status;
  // It filled the cell (what did not fit is counted); unseen since, it is
  // retired within retire_after_ms (and a status period).
  ASSERT_TRUE(eventually([&] { status.read(src.status); return status.by_reason["capacity_full"] >= 10000u - 64; },
                         std::chrono::seconds(10)))
      << "frames " << status.frames_received << ", input errors " << status.input_errors;
  // cube_1 and cube_2 stream; cube_2 is removed by its source.
  const io::LogFrame both{0, {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1},
                              {"cube_2", "cube", {0, 0, 0.075}, {0, 0, 0, 1}, -1}}, 0};
  ASSERT_TRUE(eventually([&] { send(both); status.read(src.status); return status.objects_retired >= 64 && status.objects == 2; },
                         std::chrono::seconds(15)))
      << "retired " << status.objects_retired << ", objects " << status.objects;
  ProcessResult echo = run(echo_command(cell, 0.5));
  EXPECT_NE(echo.out.find("[\"cube_2\",\"on_top_of\",\"cube_1\"]"), std::string::npos) << echo.out;
  EXPECT_EQ(echo.out.find("junk_"), std::string::npos) << "the junk's triplets left with it";
  // The source removes cube_2. (The echo above may have taken longer than
  // retire_after_ms on a loaded machine: both are sent again first, so
  // cube_2 is there to be removed, and cube_1 stays.)
  const io::LogFrame removal{0, {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1}}, 0, {"cube_2"}};
  ASSERT_TRUE(eventually(
      [&] {
        send(both);
        send(removal);
        status.read(src.status);
        return status.objects == 1 && status.objects_removed >= 1;
      },
      std::chrono::seconds(10)))
      << "objects " << status.objects << ", removed " << status.objects_removed;
  echo = run(echo_command(cell, 0.5));
  EXPECT_EQ(echo.out.find("cube_2"), std::string::npos) << echo.out;
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::milliseconds(1500)), 0) << sgd.err();
}

// An endpoint on the cell's topics that can never match (another type
// under the same name) is named by sgd and counted, not silently ignored.
TEST(Service, AnEndpointThatCannotMatchIsReported) {
  const std::string cell = cell_for("foreign");
  Background sgd(sgd_command(cell));
  ASSERT_TRUE(eventually([&] { return sgd.err().find("listening") != std::string::npos; }, std::chrono::seconds(15)));
  Source src(cell);
  const dds_entity_t topic = dds_create_topic(src.participant->handle(), &sg_msgs_msg_dds__Triplet__desc,
                                              dds::topic_name(dds::Topic::kPoses, cell).c_str(), nullptr, nullptr);
  ASSERT_GT(topic, 0);
  ASSERT_GT(dds_create_writer(src.participant->handle(), topic, nullptr, nullptr), 0);
  ASSERT_TRUE(eventually([&] { return sgd.err().find("has type sg_msgs::msg::dds_::Triplet_") != std::string::npos; },
                         std::chrono::seconds(10)))
      << sgd.err();
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::milliseconds(1500)), 0) << sgd.err();
}

// One cell, one sgd: a second one sees the first in its status and refuses
// to start, saying who serves the cell.
TEST(Service, ASecondSgdForACellRefusesToStart) {
  const std::string cell = cell_for("twice");
  Background first(sgd_command(cell));
  Background echo(echo_command(cell, 5));
  wait_until_serving(echo);
  const ProcessResult second = run_with_timeout(sgd_command(cell), std::chrono::seconds(30));
  EXPECT_EQ(second.exit_code, 1) << second.err;
  // Found at start (the usual case), or, if discovery took longer than
  // its start-up wait on a loaded machine, within its first status second.
  EXPECT_TRUE(second.err.find("is already served by sgd pid") != std::string::npos ||
              second.err.find("is served by an older sgd pid") != std::string::npos)
      << second.err;
  EXPECT_TRUE(first.running()) << first.err();
}

TEST(Service, SigtermEndsItWithinOneSecond) {
  Background sgd(sgd_command(cell_for("sigterm")));
  ASSERT_TRUE(eventually([&] { return sgd.err().find("listening") != std::string::npos; }, std::chrono::seconds(10)));
  const auto start = std::chrono::steady_clock::now();
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::milliseconds(1000)), 0) << sgd.err();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_NE(sgd.err().find("stopped after"), std::string::npos);
}

TEST(Service, BadArgumentsAndConfigsExitTwo) {
  const ProcessResult help = run(bin("sgd") + " --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--config", "--cell", "--dds-config"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option << " not in:\n" << help.out;
  }
  const ProcessResult no_value = run(bin("sgd") + " --config");
  EXPECT_EQ(no_value.exit_code, 2);
  EXPECT_NE(no_value.err.find("sgd: --config needs a value"), std::string::npos) << no_value.err;
  const ProcessResult long_cell = run(bin("sgd") + " --cell " + std::string(64, 'c'));
  EXPECT_EQ(long_cell.exit_code, 2);
  EXPECT_NE(long_cell.err.find("at most 63"), std::string::npos) << long_cell.err;
  const ProcessResult stray = run(bin("sgd") + " cell.toml");
  EXPECT_EQ(stray.exit_code, 2);
  EXPECT_NE(stray.err.find("unexpected argument 'cell.toml'"), std::string::npos) << stray.err;
  const ProcessResult typo = run(bin("sgd") + " --confg x");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("did you mean '--config'"), std::string::npos) << typo.err;
  const ProcessResult missing = run(bin("sgd") + " --config /nonexistent.toml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent.toml"), std::string::npos);
  EXPECT_EQ(run(bin("sg") + " echo --format xml").exit_code, 2);
  // A DDS config Cyclone refuses is bad input too, and so is an unreadable
  // CYCLONEDDS_URI, named as such.
  TempDir dir;
  const auto bad = dir.path() / "bad.xml";
  std::ofstream(bad) << "<CycloneDDS><Domain><General><NoSuchSetting/></General></Domain></CycloneDDS>\n";
  const ProcessResult refused = run_with_timeout(bin("sgd") + " --cell c1 --dds-config " + shell_quoted(bad), std::chrono::seconds(20));
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("Cyclone DDS refused the config"), std::string::npos) << refused.err;
  const ProcessResult uri =
      run_with_timeout("env CYCLONEDDS_URI=file:///nonexistent/cyclone.xml " + bin("sgd") + " --cell c2", std::chrono::seconds(20));
  EXPECT_EQ(uri.exit_code, 2) << uri.err;
  EXPECT_NE(uri.err.find("CYCLONEDDS_URI names /nonexistent/cyclone.xml: no such file"), std::string::npos) << uri.err;
  const ProcessResult bad_name = run(bin("sgd") + " --cell 7cell");
  EXPECT_EQ(bad_name.exit_code, 2);
  EXPECT_NE(bad_name.err.find("starts with a digit"), std::string::npos) << bad_name.err;
}

}  // namespace
}  // namespace sg::test
