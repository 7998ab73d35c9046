// Acceptance (docs/DEMONSTRATION.md "Segmentation"): the thesis's two tests,
// played by sg-sim, cut by `sg segment` into the actions a person did —
// test 1 into two pick-and-place actions (cube_1 onto cube_2, cone_1 onto
// cube_1), test 2 into one (cube_3 off the tower, tilted, put on the table)
// — each with the effects the states of docs/SEMANTICS.md imply.

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "thesis_states.hpp"

namespace sg::test {
namespace {

// "x attr" / "x pred y", as the states are written, from a JSON triplet.
std::string fact(const nlohmann::json& t) {
  const std::string s = t[0], r = t[1], o = t[2];
  return s == o ? s + " " + r : s + " " + r + " " + o;
}

std::set<std::string> facts(const nlohmann::json& list) {
  std::set<std::string> out;
  for (const auto& t : list) out.insert(fact(t));
  return out;
}

// The facts of `to` not in `from` whose every id is one of `objects`.
std::set<std::string> gained(const Graph& from, const Graph& to, const std::set<std::string>& objects) {
  std::set<std::string> out;
  for (const std::string& f : to) {
    if (from.count(f) != 0) continue;
    std::istringstream words(f);
    std::string s, r, o;
    words >> s >> r >> o;
    if (objects.count(s) != 0 && (o.empty() || objects.count(o) != 0)) out.insert(f);
  }
  return out;
}

struct Expected {
  std::string held;
  std::set<std::string> objects;
  std::size_t from, to;  // the states before and after it
};

void expect_actions(const std::string& scenario, const std::vector<Graph>& states, const std::vector<Expected>& expected,
                    const std::string& sim_flags = "") {
  TempDir dir;
  const std::filesystem::path log = dir / "poses.jsonl";
  play(scenario, sim_flags, {}, log);
  const ProcessResult r = run(bin("sg") + " segment --poses " + shell_quoted(log) + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_EQ(facts(s["initial"]), states.front());
  ASSERT_EQ(s["actions"].size(), expected.size()) << s.dump(2);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const nlohmann::json& a = s["actions"][i];
    const Expected& e = expected[i];
    SCOPED_TRACE("action " + std::to_string(i + 1));
    EXPECT_EQ(a["gripper"], "gripper_1");
    EXPECT_EQ(a["held"], e.held);
    EXPECT_EQ(a["objects"].get<std::set<std::string>>(), e.objects);
    EXPECT_LT(a["start"].get<double>(), a["end"].get<double>());
    if (i > 0) {
      EXPECT_LT(s["actions"][i - 1]["end"].get<double>(), a["start"].get<double>());
    }
    // Settled on both sides: the states the test passes through.
    EXPECT_EQ(facts(a["before"]), states[e.from]);
    EXPECT_EQ(facts(a["after"]), states[e.to]);
    EXPECT_EQ(facts(a["added"]), gained(states[e.from], states[e.to], e.objects));
    EXPECT_EQ(facts(a["deleted"]), gained(states[e.to], states[e.from], e.objects));
    EXPECT_FALSE(a["added"].empty());
  }
}

TEST(Segment, Test1IsTwoPickAndPlaceActions) {
  expect_actions("thesis_test1_stacking.toml", kTest1,
                 {{"cube_1", {"cube_1", "cube_2"}, 0, 3}, {"cone_1", {"cone_1", "cube_1"}, 3, 6}});
}

TEST(Segment, Test2IsOneActionUnstackTiltAndPutDown) {
  expect_actions("thesis_test2_unstack_tilt.toml", kTest2, {{"cube_3", {"cube_2", "cube_3"}, 0, kTest2.size() - 1}});
}

// Under pose noise, as a camera gives it: the same two actions.
TEST(Segment, Test1UnderNoiseIsTheSameTwoActions) {
  expect_actions("thesis_test1_stacking.toml", kTest1,
                 {{"cube_1", {"cube_1", "cube_2"}, 0, 3}, {"cone_1", {"cone_1", "cube_1"}, 3, 6}},
                 "--noise-pos 0.001 --noise-rot 0.0087 --seed 11");
}

TEST(Segment, BadInputExitsTwoAndAnEmptyLogHasNoAction) {
  TempDir dir;
  EXPECT_EQ(run(bin("sg") + " segment --poses " + shell_quoted(dir / "none.jsonl")).exit_code, 2);
  const ProcessResult neither = run(bin("sg") + " segment");
  EXPECT_EQ(neither.exit_code, 2);
  EXPECT_NE(neither.err.find("--poses LOG.jsonl or --cell NAME is required"), std::string::npos) << neither.err;
  EXPECT_EQ(run(bin("sg") + " segment --cell c1 --poses " + shell_quoted(dir / "none.jsonl")).exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " segment --cell 'no such' --timeout 1").exit_code, 2);
  // Live, with no sgd for the cell: said, exit 1.
  const std::string dds = shell_quoted(std::filesystem::path(SG_SOURCE_CONFIG_DIR) / "dds" / "loopback.xml");
  const ProcessResult none = run(bin("sg") + " segment --cell nobody_" + std::to_string(getpid()) +
                                 " --timeout 0.5 --dds-config " + dds);
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no scene graph of cell nobody_"), std::string::npos) << none.err;
  std::ofstream(dir / "cell.toml") << "[segment]\nsettle_ms = -1\n";
  const ProcessResult bad = run(bin("sg") + " segment --config " + shell_quoted(dir / "cell.toml") + " --poses " +
                                shell_quoted(dir / "none.jsonl"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("cell.toml:2"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("segment.settle_ms"), std::string::npos) << bad.err;
  std::ofstream(dir / "empty.jsonl") << "";
  const ProcessResult empty = run(bin("sg") + " segment --poses " + shell_quoted(dir / "empty.jsonl"));
  EXPECT_EQ(empty.exit_code, 0) << empty.err;
  EXPECT_EQ(empty.out, "0 actions\n");
}

}  // namespace
}  // namespace sg::test
