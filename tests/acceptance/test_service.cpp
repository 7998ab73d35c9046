// The service end to end over DDS, in separate processes, as a cell runs it:
// sgd, a pose source (sg-sim --publish), subscribers (sg echo).

#include <unistd.h>

#include <cmath>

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

TEST(Service, InvalidSamplesAreCountedAndStaleObjectsReported) {
  const std::string cell = cell_for("bad_input");
  Background sgd(sgd_command(cell));
  Expected<dds::Participant> p = dds::Participant::create(std::filesystem::path(kDds));
  ASSERT_TRUE(p) << p.error().message;
  const auto writer = p->writer(dds::Topic::kPoses);
  const auto status = p->reader(dds::Topic::kStatus);
  ASSERT_TRUE(writer && status);
  ASSERT_TRUE(dds::wait_for_reader(*writer, std::chrono::seconds(15)));
  const double nan = std::nan("");
  io::LogFrame frame{0,
                     {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cube_2", "cube", {nan, 0, 0.025}, {0, 0, 0, 1}, -1},
                      {"cube_3", "cube", {0.2, 0, 0.025}, {0, 0, 0, 0}, -1},
                      {"cube_4", "cube", {0.4, 0, 0.025}, {0, 0, 0, 3}, -1},
                      {"pyramid_1", "pyramid", {0.6, 0, 0.025}, {0, 0, 0, 1}, -1}},
                     0};
  dds::PoseArrayMessage msg;
  sg_msgs_msg_dds__Status_ last{};
  std::vector<std::string> stale;
  auto read_status = [&] {
    dds::take_each<sg_msgs_msg_dds__Status_>(*status, [&](const sg_msgs_msg_dds__Status_& st) {
      if (cell != st.cell) return;
      last = st;
      last.stale_objects = {};
      stale.assign(st.stale_objects._buffer, st.stale_objects._buffer + st.stale_objects._length);
    });
  };
  // A source that streams: the frame again until sgd has counted it.
  std::uint64_t sequence = 0;
  ASSERT_TRUE(eventually(
      [&] {
        if (!msg.fill(cell, ++sequence, frame)) return false;
        dds_write(*writer, &msg.sample());
        read_status();
        return last.input_errors >= 4 && last.objects == 1;
      },
      std::chrono::seconds(15)))
      << "status: input_errors " << last.input_errors << ", objects " << last.objects << ", cycles " << last.cycles;
  EXPECT_EQ(last.input_errors % 4, 0u) << "four bad samples a frame";
  // Then it falls silent: past the cell's 1 s, cube_1 is stale.
  ASSERT_TRUE(eventually(
      [&] {
        read_status();
        return stale == std::vector<std::string>{"cube_1"};
      },
      std::chrono::seconds(10)));
  EXPECT_GT(last.cycles, 0u);
  EXPECT_EQ(last.pool_capacity, 1024u);
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::milliseconds(1500)), 0);
  const std::string log = sgd.err();
  EXPECT_NE(log.find("'cube_2'): non-finite number"), std::string::npos) << log;
  EXPECT_NE(log.find("'cube_3'): zero quaternion"), std::string::npos) << log;
  EXPECT_NE(log.find("'cube_4'): quaternion not of unit norm"), std::string::npos) << log;
  EXPECT_NE(log.find("unknown type 'pyramid'"), std::string::npos) << log;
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
}

}  // namespace
}  // namespace sg::test
