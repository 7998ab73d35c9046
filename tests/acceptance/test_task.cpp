// Acceptance (docs/DEMONSTRATION.md "Following a taught task"): the thesis's
// stacking kept as a task (`sg task learn`) and followed (`sg task follow`)
// in new executions — other objects in other places pass step by step; an
// execution that does something else fails at its step with what is missing
// and present; one that stops early fails at the step it skipped; and live,
// on a cell that sgd serves while sg-sim plays the new execution.

#include <unistd.h>

#include "thesis_states.hpp"

namespace sg::test {
namespace {

std::filesystem::path log_of(const std::filesystem::path& scenario, const std::filesystem::path& log,
                             const std::string& flags = "") {
  const ProcessResult sim =
      run(bin("sg-sim") + " --scenario " + shell_quoted(scenario) + " --out " + shell_quoted(log) + " " + flags);
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  return log;
}

struct Taught {
  TempDir dir;
  std::filesystem::path task = dir / "task.toml";
  Taught() {
    const std::filesystem::path demo = log_of(scenario_path("thesis_test1_stacking.toml"), dir / "demo.jsonl");
    const ProcessResult r = run(bin("sg") + " task learn --poses " + shell_quoted(demo) + " --out " + shell_quoted(task));
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  [[nodiscard]] ProcessResult follow(const std::filesystem::path& log, const std::string& flags = "") const {
    return run(bin("sg") + " task follow " + shell_quoted(task) + " --poses " + shell_quoted(log) + " " + flags);
  }
};

TEST(Task, TaughtOnOneTowerItIsFollowedWithOtherObjectsInOtherPlaces) {
  const Taught t;
  const std::string text = read_text(t.task);
  EXPECT_NE(text.find("held = \"cube_1\"\nobjects = [\"cube_1\", \"cube_2\"]"), std::string::npos) << text;
  EXPECT_NE(text.find("post = \"on_top_of(cube_1, cube_2), stacked(cube_1), blocked(cube_2), not graspable(cube_2)\""),
            std::string::npos)
      << text;
  const std::filesystem::path moved = log_of(scenario_path("thesis_test1_elsewhere.toml"), t.dir / "moved.jsonl");
  const ProcessResult r = t.follow(moved);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("step 1 of 2 (gripper_1 moves cube_1), at t=5.000 .. 12.000 (cube_1 -> part_7, cube_2 -> part_8)\n"
                       "  precondition: hold\n  effects: hold\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(cone_1 -> cap_3, cube_1 -> part_7)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("followed: 2 steps of task.toml done"), std::string::npos) << r.out;
  // Under pose noise too.
  const std::filesystem::path noisy =
      log_of(scenario_path("thesis_test1_elsewhere.toml"), t.dir / "noisy.jsonl", "--noise-pos 0.001 --noise-rot 0.0087 --seed 5");
  EXPECT_EQ(t.follow(noisy).exit_code, 0) << t.follow(noisy).out;
}

TEST(Task, AnExecutionThatDoesSomethingElseOrStopsEarlyFailsAtItsStep) {
  const Taught t;
  // Four cubes unstacked: its first action takes cube_4 off cube_3, which
  // is not stacking a free cube on a free one. Step 1 fails, saying why.
  const std::filesystem::path tower = log_of(scenario_path("tower_of_four_unstack.toml"), t.dir / "tower.jsonl");
  ProcessResult r = t.follow(tower);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("step 1 of 2 (gripper_1 moves cube_1), at t=4.000 .. 11.500 (cube_1 -> cube_4, cube_2 -> cube_3)\n"
                       "  precondition: does not hold\n  missing: graspable(cube_3)\n"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("step 2"), std::string::npos) << r.out;  // it stops there
  // The moved scene cut after its first action (its first 14 s): step 2
  // was not done.
  const std::filesystem::path moved = log_of(scenario_path("thesis_test1_elsewhere.toml"), t.dir / "moved.jsonl");
  std::ifstream in(moved);
  std::ofstream cut(t.dir / "cut.jsonl");
  for (std::string line; std::getline(in, line) && line.find("\"t\": 14.0,") == std::string::npos;) cut << line << '\n';
  cut.close();
  r = t.follow(t.dir / "cut.jsonl");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("step 2 of 2 (gripper_1 moves cone_1): not done: the execution has 1 action"), std::string::npos)
      << r.out;
  // An object given a wrong mapping: the mapped precondition says so.
  r = t.follow(moved, "--map cube_2=cap_3");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("cube_2 -> cap_3"), std::string::npos) << r.out;
}

TEST(Task, BadInputExitsTwo) {
  const Taught t;
  EXPECT_EQ(t.follow(t.dir / "none.jsonl").exit_code, 2);
  EXPECT_EQ(t.follow(t.dir / "demo.jsonl", "--map cube_1").exit_code, 2);
  std::ofstream(t.dir / "bad.toml") << "[[step]]\npre = \"on_top_of(cube_1)\"\npost = \"upright(cube_1)\"\n";
  const ProcessResult r =
      run(bin("sg") + " task follow " + shell_quoted(t.dir / "bad.toml") + " --poses " + shell_quoted(t.dir / "demo.jsonl"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.toml:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("on_top_of relates two objects"), std::string::npos) << r.err;
  EXPECT_EQ(run(bin("sg") + " task teach").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " task --help").exit_code, 0);
}

// Live: sgd serves a cell, sg task follow --cell follows it while sg-sim
// publishes the moved execution (at 10x its pace); with the cubes mapped,
// it says each next step's precondition before the step is done.
TEST(Task, FollowedLiveStepByStepWithEachNextPrecondition) {
  const Taught t;
  const std::string cell = "task_live_" + std::to_string(getpid());
  const std::string dds = shell_quoted(std::filesystem::path(SG_SOURCE_CONFIG_DIR) / "dds" / "loopback.xml");
  Background sgd(bin("sgd") + " --cell " + cell + " --dds-config " + dds);
  Background follow(bin("sg") + " task follow " + shell_quoted(t.task) + " --cell " + cell + " --dds-config " + dds +
                    " --map cube_1=part_7,cube_2=part_8,cone_1=cap_3 --timeout 20");
  ASSERT_TRUE(eventually([&] { return follow.err().find("following cell " + cell) != std::string::npos; },
                         std::chrono::seconds(20)))
      << follow.err() << sgd.err();
  const ProcessResult sim = run(bin("sg-sim") + " --scenario " + shell_quoted(scenario_path("thesis_test1_elsewhere.toml")) +
                                " --publish --cell " + cell + " --speed 10 --dds-config " + dds);
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_EQ(follow.wait_exit(std::chrono::seconds(20)), 0) << follow.out() << follow.err();
  const std::string out = follow.out();
  EXPECT_NE(out.find("step 1 of 2 (gripper_1 moves cube_1) next: its precondition holds\n"), std::string::npos) << out;
  EXPECT_NE(out.find("step 1 of 2 (gripper_1 moves cube_1), at t=5."), std::string::npos) << out;
  EXPECT_NE(out.find("(cube_1 -> part_7, cube_2 -> part_8)\n  precondition: hold\n  effects: hold\n"), std::string::npos)
      << out;
  EXPECT_NE(out.find("step 2 of 2 (gripper_1 moves cone_1) next: its precondition holds\n"), std::string::npos) << out;
  EXPECT_NE(out.find("followed: 2 steps of task.toml done"), std::string::npos) << out;
  EXPECT_LT(out.find("step 1 of 2 (gripper_1 moves cube_1), at"), out.find("step 2 of 2 (gripper_1 moves cone_1) next"));
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::seconds(5)), 0) << sgd.err();
}

// Live, an execution that stops after its first action: at --timeout the
// step it is at is said not done, exit 1.
TEST(Task, FollowedLiveAnExecutionThatStopsIsNotDoneAtItsStep) {
  const Taught t;
  const std::string cell = "task_stop_" + std::to_string(getpid());
  const std::string dds = shell_quoted(std::filesystem::path(SG_SOURCE_CONFIG_DIR) / "dds" / "loopback.xml");
  // The moved scene's first 14 s: part_7 stacked on part_8, nothing more.
  const std::filesystem::path moved = log_of(scenario_path("thesis_test1_elsewhere.toml"), t.dir / "moved.jsonl");
  std::ifstream in(moved);
  std::ofstream cut(t.dir / "cut.jsonl");
  for (std::string line; std::getline(in, line) && line.find("\"t\": 14.0,") == std::string::npos;) cut << line << '\n';
  cut.close();
  Background sgd(bin("sgd") + " --cell " + cell + " --dds-config " + dds);
  Background follow(bin("sg") + " task follow " + shell_quoted(t.task) + " --cell " + cell + " --dds-config " + dds +
                    " --timeout 4");  // past sg replay's start, which waits for discovery
  ASSERT_TRUE(eventually([&] { return follow.err().find("following cell " + cell) != std::string::npos; },
                         std::chrono::seconds(20)))
      << follow.err() << sgd.err();
  const ProcessResult replay =
      run(bin("sg") + " replay " + shell_quoted(t.dir / "cut.jsonl") + " --cell " + cell + " --speed 10 --dds-config " + dds);
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  ASSERT_EQ(follow.wait_exit(std::chrono::seconds(20)), 1) << follow.out() << follow.err();
  const std::string out = follow.out();
  EXPECT_NE(out.find("step 1 of 2 (gripper_1 moves cube_1), at t="), std::string::npos) << out;
  EXPECT_NE(out.find("step 2 of 2 (gripper_1 moves cone_1): not done: the execution has 1 action\n"), std::string::npos)
      << out;
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::seconds(5)), 0) << sgd.err();
}

}  // namespace
}  // namespace sg::test
