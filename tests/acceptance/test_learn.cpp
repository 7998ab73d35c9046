// Acceptance (docs/DEMONSTRATION.md "Learning operators"): operators learned
// by `sg learn` from the thesis's demonstrations, used unchanged by `sg check`
// in another scene — the learned stacking holds for a new pair of cubes and
// fails, with its reasons, on a blocked one.

#include <nlohmann/json.hpp>

#include "thesis_states.hpp"

namespace sg::test {
namespace {

std::filesystem::path log_of(const TempDir& dir, const std::string& scenario, const std::string& flags = "") {
  const std::filesystem::path log = dir / (scenario + "_" + std::to_string(flags.size()) + ".jsonl");
  play(scenario, flags, {}, log);
  return log;
}

ProcessResult learn(const std::string& args) { return run(bin("sg") + " learn " + args); }

TEST(Learn, TheThesisStackingTaughtOnceIsCheckedInAnotherScene) {
  TempDir dir;
  const std::filesystem::path demo = log_of(dir, "thesis_test1_stacking.toml");
  const std::filesystem::path learned = dir / "learned.toml";
  const ProcessResult r = learn(shell_quoted(demo) + " --out " + shell_quoted(learned));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 actions in 1 demonstration, 2 operators"), std::string::npos) << r.err;
  const std::string text = read_text(learned);
  // cube_1 onto cube_2, then cone_1 onto cube_1: two operators, typed by
  // their examples, the gripper last.
  EXPECT_NE(text.find("name = \"place_on\"\nparams = [\"?x:cube\", \"?y:cube\", \"?g:gripper\"]"), std::string::npos)
      << text;
  EXPECT_NE(text.find("name = \"place_on_2\"\nparams = [\"?x:cone\", \"?y:cube\", \"?g:gripper\"]"), std::string::npos)
      << text;
  EXPECT_NE(text.find("post = \"blocked(?y), on_top_of(?x, ?y), stacked(?x), not graspable(?y)\""), std::string::npos)
      << text;

  // Another scene, other cubes: four cubes unstacked onto the table. At
  // its end every cube is free: cube_3 onto cube_4 may be done...
  const std::filesystem::path tower = log_of(dir, "tower_of_four_unstack.toml");
  const std::string check = bin("sg") + " check --actions " + shell_quoted(learned) + " --poses " + shell_quoted(tower);
  ProcessResult c = run(check + " --at 39 --action place_on cube_3 cube_4");
  EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
  EXPECT_NE(c.out.find("pre: holds"), std::string::npos) << c.out;
  // ... and its post is not there yet.
  c = run(check + " --at 39 --action place_on cube_3 cube_4 --post");
  EXPECT_EQ(c.exit_code, 1) << c.out << c.err;
  // At its start cube_2 is in the tower, blocked: the learned precondition
  // fails, saying why.
  c = run(check + " --at 2 --action place_on cube_1 cube_2");
  EXPECT_EQ(c.exit_code, 1) << c.out << c.err;
  EXPECT_NE(c.out.find("missing: graspable(cube_2)"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("present, must not be: blocked(cube_2)"), std::string::npos) << c.out;
}

TEST(Learn, ExamplesWhoseEffectsUnifyAreOneOperatorWithTheirSupport) {
  TempDir dir;
  const std::filesystem::path clean = log_of(dir, "thesis_test1_stacking.toml");
  const std::filesystem::path noisy = log_of(dir, "thesis_test1_stacking.toml", "--noise-pos 0.001 --noise-rot 0.0087 --seed 11");
  ProcessResult r = learn(shell_quoted(clean) + " " + shell_quoted(noisy) + " --out -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("4 actions in 2 demonstrations, 2 operators"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("# 2 examples: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("graspable(?y) 2/2;"), std::string::npos) << r.out;
  // Fewer examples than asked for: nothing learned, exit 1, said.
  r = learn(shell_quoted(clean) + " --out - --min-examples 2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nothing to learn"), std::string::npos) << r.err;
}

// The PDDL domain and problem, read back by a PDDL parser nobody here wrote
// (pddl-workspace, the VS Code PDDL extension's; tests/demonstration/node,
// installed by scripts/install-deps). Fails, never skips, without it.
TEST(Learn, ThePddlDomainAndProblemAreReadByAnotherParser) {
  TempDir dir;
  const std::filesystem::path demo = log_of(dir, "thesis_test1_stacking.toml");
  const std::filesystem::path domain = dir / "cell.pddl", problem = dir / "cell.problem.pddl";
  const ProcessResult r = learn(shell_quoted(demo) + " --out " + shell_quoted(dir / "learned.toml") + " --pddl " +
                                shell_quoted(domain));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::filesystem::path reader =
      std::filesystem::path(SG_SOURCE_CONFIG_DIR).parent_path() / "tests" / "demonstration" / "node" / "pddl_read.mjs";
  const ProcessResult read = run("node " + shell_quoted(reader) + " " + shell_quoted(domain) + " " + shell_quoted(problem));
  ASSERT_EQ(read.exit_code, 0) << read.err << "\n(the packages of tests/demonstration/node: scripts/install-deps)";
  const nlohmann::json j = nlohmann::json::parse(read.out);
  EXPECT_EQ(j["domain"], "thesis_cell");
  EXPECT_EQ(j["requirements"], nlohmann::json({":strips", ":typing", ":negative-preconditions"}));
  EXPECT_EQ(j["types"], nlohmann::json({"cone", "cube", "gripper"}));
  ASSERT_EQ(j["actions"].size(), 2u) << j.dump(2);
  const nlohmann::json& place = j["actions"][0];
  EXPECT_EQ(place["name"], "place_on");
  EXPECT_EQ(place["parameters"], nlohmann::json({"x:cube", "y:cube", "g:gripper"}));
  EXPECT_NE(place["precondition"].get<std::string>().find("(not (on_top_of ?x ?y))"), std::string::npos) << place;
  EXPECT_EQ(place["effect"], "(and (blocked ?y) (on_top_of ?x ?y) (stacked ?x) (not (graspable ?y)))");
  // The problem: the demonstration's objects, its initial state (state 1
  // of the test, seven facts) and its final one as the goal.
  EXPECT_EQ(j["problemDomain"], "thesis_cell");
  EXPECT_EQ(j["objects"]["cube"], nlohmann::json({"cube_1", "cube_2"}));
  EXPECT_EQ(j["objects"]["gripper"], nlohmann::json({"gripper_1"}));
  EXPECT_EQ(j["init"].size(), kTest1.front().size());
  EXPECT_NE(read_text(problem).find("(on_top_of cone_1 cube_1)"), std::string::npos);
}

TEST(Learn, BadInputExitsTwoAndADemonstrationWithoutActionsOne) {
  TempDir dir;
  EXPECT_EQ(learn("--out -").exit_code, 2);  // no demonstration
  EXPECT_EQ(learn(shell_quoted(dir / "none.jsonl") + " --out -").exit_code, 2);
  const std::filesystem::path still = log_of(dir, "static_tower.toml");
  const ProcessResult r = learn(shell_quoted(still) + " --out -");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("0 actions in 1 demonstration"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sg::test
