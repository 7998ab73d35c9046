// Acceptance (docs/CONDITIONS.md "Actions"): a cobot program's checks along
// the thesis's two tests, as it makes them — sg-sim plays the scene, and at
// each operation of the test `sg check` is asked, over the pose log, whether
// the action's precondition holds in the state before it and its effects in
// the state after; and at every graph in between, that the effects do not
// hold yet, what is missing or present, and the plugins' reasons.

#include <nlohmann/json.hpp>

#include <cstdio>

#include "thesis_states.hpp"

namespace sg::test {
namespace {

std::string time_text(double t) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", t);  // the cycles fall on whole milliseconds
  return text;
}

// `sg check`'s JSON answers, one per time, in time order.
std::vector<nlohmann::json> check(const std::filesystem::path& log, const Operation& op, bool post,
                                  const std::vector<double>& times) {
  std::string at, args;
  for (const double t : times) at += (at.empty() ? "" : ",") + time_text(t);
  for (const std::string& a : op.args) args += " " + a;
  const ProcessResult r = run(bin("sg") + " check --poses " + shell_quoted(log) + " --format json --at " + at +
                              " --action " + op.action + args + (post ? " --post" : ""));
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  std::vector<nlohmann::json> answers;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) answers.push_back(nlohmann::json::parse(line));
  EXPECT_EQ(answers.size(), times.size()) << r.out << r.err;
  return answers;
}

void expect_checks_along(const std::string& scenario, const std::vector<Graph>& states,
                         const std::vector<Operation>& operations, const std::string& sim_flags = "") {
  TempDir dir;
  const std::filesystem::path log = dir / "poses.jsonl";
  const Evaluation e = play(scenario, sim_flags, {}, log);
  // The time each state is first reached, in order.
  std::vector<double> reached;
  for (const auto& [t, g] : e.graphs) {
    if (reached.size() < states.size() && g == states[reached.size()]) reached.push_back(t);
  }
  ASSERT_EQ(reached.size(), states.size()) << "the scene does not pass through the test's states:\n" << e.log;
  for (const Operation& op : operations) {
    const std::string what = op.action + " from state " + std::to_string(op.before + 1) + " to " +
                             std::to_string(op.after + 1);
    const auto pre = check(log, op, false, {reached[op.before]});
    ASSERT_EQ(pre.size(), 1u);
    EXPECT_TRUE(pre[0]["holds"].get<bool>()) << what << ": pre\n" << pre[0].dump(2);
    // Every graph from the state before up to (not including) the state
    // after: the effects are not there yet, and the answer says what lacks.
    std::vector<double> between;
    for (const auto& [t, g] : e.graphs) {
      if (t >= reached[op.before] && t < reached[op.after]) between.push_back(t);
    }
    between.push_back(reached[op.after]);
    const auto post = check(log, op, true, between);
    ASSERT_EQ(post.size(), between.size());
    for (std::size_t i = 0; i + 1 < post.size(); ++i) {
      EXPECT_FALSE(post[i]["holds"].get<bool>()) << what << ": post already at t=" << between[i];
      EXPECT_FALSE(post[i]["missing"].empty() && post[i]["present"].empty())
          << what << ": a failure says why, at t=" << between[i] << "\n" << post[i].dump(2);
      // ... and, in the plugins' own numbers or words, why each atom is as it is.
      EXPECT_FALSE(post[i]["reasons"].empty()) << what << ": no reason at t=" << between[i] << "\n" << post[i].dump(2);
    }
    EXPECT_TRUE(post.back()["holds"].get<bool>()) << what << ": post\n" << post.back().dump(2);
  }
}

TEST(ThesisActions, Test1Stacking) { expect_checks_along("thesis_test1_stacking.toml", kTest1, kTest1Operations); }

TEST(ThesisActions, Test2UnstackAndTilt) {
  expect_checks_along("thesis_test2_unstack_tilt.toml", kTest2, kTest2Operations);
}

// Under pose noise, as a camera gives it: the same checks at the same
// operations.
TEST(ThesisActions, Test1StackingUnderNoise) {
  expect_checks_along("thesis_test1_stacking.toml", kTest1, kTest1Operations,
                      "--noise-pos 0.001 --noise-rot 0.0087 --seed 11");
}

// The gripper left out: the check names the one that fits.
TEST(ThesisActions, AFreeGripperIsNamed) {
  TempDir dir;
  const std::filesystem::path log = dir / "poses.jsonl";
  play("thesis_test1_stacking.toml", "", {}, log);
  const ProcessResult r = run(bin("sg") + " check --poses " + shell_quoted(log) +
                              " --format json --at 6 --action stack cube_1 cube_2");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto a = nlohmann::json::parse(r.out);
  EXPECT_EQ(a["variables"], nlohmann::json::array({"g"}));
  EXPECT_EQ(a["bindings"], nlohmann::json::parse(R"([["gripper_1"]])"));
}

}  // namespace
}  // namespace sg::test
