// `sg check` as a cobot script runs it (docs/CONDITIONS.md "sg check"): a
// condition or an action's pre/post over a pose log at given times, the
// answer in text and JSON, the exit code a shell line branches on (0 holds,
// 1 does not, 2 bad input), and every kind of bad input said with its place.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"
#include "sg/io/pose_log.hpp"
#include "thesis_text.hpp"

namespace sg::test {
namespace {

using io::LogFrame;
using io::LogObject;

constexpr std::int64_t kMs = 1'000'000;  // ns

LogObject cube(const std::string& id, double x, double y, double z) { return {id, "cube", {x, y, z}, {0, 0, 0, 1}, -1}; }
LogObject gripper(double x, double y, double z, bool closed) {
  return {"gripper_1", "gripper", {x, y, z}, {0, 0, 0, 1}, static_cast<std::int8_t>(closed)};
}

// cube_1 beside cube_2 until t = 1 s, then on it; the gripper open, away.
std::filesystem::path stacking_log(const TempDir& dir) {
  const std::filesystem::path file = dir / "poses.jsonl";
  std::ofstream out(file);
  for (int k = 0; k <= 200; ++k) {
    LogFrame f{k * 10 * kMs, {gripper(0.4, 0.4, 0.4, false), cube("cube_2", 0, 0, 0.025)}, 0};
    f.objects.push_back(k < 100 ? cube("cube_1", 0.2, 0, 0.025) : cube("cube_1", 0, 0, 0.075));
    out << io::format_frame_line(f) << "\n";
  }
  return file;
}

class SgCheck : public ::testing::Test {
 protected:
  ProcessResult check(const std::string& args) {
    return run(bin("sg") + " check --config " + shell_quoted(immediate_thesis_file()) + " --poses " +
               shell_quoted(log_) + " " + args);
  }
  TempDir dir_;
  std::filesystem::path log_ = stacking_log(dir_);
};

TEST_F(SgCheck, AConditionAtTimesSaysHoldsOrWhyNot) {
  const ProcessResult r = check("--at 0.5,1.5 \"on_top_of(cube_1, cube_2), not held(cube_1)\"");
  EXPECT_EQ(r.exit_code, 1) << r.err;  // not at 0.5
  EXPECT_EQ(r.out,
            "t=0.500 on_top_of(cube_1, cube_2), not held(cube_1): does not hold\n"
            "  missing: on_top_of(cube_1, cube_2) — cube_1 does not rest over cube_2\n"
            "t=1.500 on_top_of(cube_1, cube_2), not held(cube_1): holds\n");
  const ProcessResult later = check("--at 1.5,2 \"on_top_of(cube_1, cube_2)\"");
  EXPECT_EQ(later.exit_code, 0) << later.err;
  // Without --at: the end of the log.
  const ProcessResult end = check("\"on_top_of(?x, ?y:cube)\"");
  EXPECT_EQ(end.exit_code, 0) << end.err;
  EXPECT_EQ(end.out, "t=2.000 on_top_of(?x, ?y:cube): holds, 1 binding\n  ?x = cube_1, ?y = cube_2\n");
}

TEST_F(SgCheck, JsonHasTheExactTimeAndEveryPartOfTheAnswer) {
  const ProcessResult r = check("--format json --at 0.999999999,1.5 \"on_top_of(?x, cube_2)\"");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  std::istringstream lines(r.out);
  std::string first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(first.rfind("{\"t\": 0.999999999, \"query\":", 0), 0u) << first;
  const auto a = nlohmann::json::parse(first), b = nlohmann::json::parse(second);
  EXPECT_FALSE(a["holds"].get<bool>());
  EXPECT_EQ(a["binding_count"], 0);
  EXPECT_TRUE(b["holds"].get<bool>());
  EXPECT_EQ(b["variables"], nlohmann::json::array({"x"}));
  EXPECT_EQ(b["bindings"], nlohmann::json::parse(R"([["cube_1"]])"));
  for (const char* key : {"literals", "missing", "present", "warnings", "nearest"}) EXPECT_TRUE(b.contains(key)) << key;
}

TEST_F(SgCheck, AnActionsPreAndPostWithTheGripperFree) {
  // The thesis cell's actions ([cell] actions): stack(?x, ?y:cube, ?g:gripper).
  const ProcessResult pre = check("--at 0.5 --action stack cube_1 cube_2");
  EXPECT_EQ(pre.exit_code, 1) << pre.err;  // nothing holds cube_1
  EXPECT_NE(pre.out.find("stack(cube_1, cube_2) pre: does not hold; nearest: ?g = gripper_1\n"
                         "  missing: holding(gripper_1, cube_1) — distance 542 mm > 0 mm (create); gripper_1 is open\n"),
            std::string::npos)
      << pre.out;
  const ProcessResult post = check("--at 1.5 --action stack cube_1 cube_2 gripper_1 --post");
  EXPECT_EQ(post.exit_code, 0) << post.out << post.err;
  EXPECT_EQ(post.out, "t=1.500 stack(cube_1, cube_2, gripper_1) post: holds\n");
}

TEST_F(SgCheck, AnUnknownObjectIsAWarningAndDoesNotHold) {
  const ProcessResult r = check("\"held(cube_9)\"");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("warning: cube_9 is not in the cell (did you mean 'cube_"), std::string::npos) << r.out;
}

TEST_F(SgCheck, BadInputIsExit2WithItsPlace) {
  struct Case {
    std::string args, says;
  } cases[] = {
      {"\"on_topof(cube_1, cube_2)\"",
       "unknown relation 'on_topof' (did you mean 'on_top_of'?)"},
      {"\"on_top_of(cube_1, cube_2\"", "\n  on_top_of(cube_1, cube_2\n"},
      {"\"not held(?x)\"", "?x"},
      {"--action stak cube_1", "has no action 'stak' (did you mean 'stack'?)"},
      {"--action pick cube_1 gripper_1 cube_2", "pick takes at most 2 arguments, pick(?x, ?g:gripper), not 3"},
      {"--action stack cube_1 gripper_1", "stack: ?y is a cube, and gripper_1 is a gripper"},
      {"--post \"held(cube_1)\"", "--post needs --action"},
      {"--action pick cube_1 \"held(cube_1)\"", "'held(cube_1)' is not an object id"},
      {"\"held(cube_1)\" --action pick cube_1", "not both"},
      {"", "a condition or --action NAME [ARG...] is required"},
      {"--at 1,x \"held(cube_1)\"", "--at"},
      {"--period-ms abc \"held(cube_1)\"", "--period-ms: needs a positive number of milliseconds"},
      {"--period-ms 0 \"held(cube_1)\"", "--period-ms: needs a positive number of milliseconds"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = check(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
  }
  const ProcessResult missing = run(bin("sg") + " check --poses " + shell_quoted(dir_ / "nope.jsonl") + " \"held(cube_1)\"");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nope.jsonl"), std::string::npos) << missing.err;
}

TEST_F(SgCheck, ACellWithoutActionsSaysSoAndTakesAFile) {
  std::string text = immediate_thesis_text();
  const std::size_t at = text.find("\nactions = ");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at + 1) - at);
  const std::filesystem::path cell = dir_ / "cell.toml";
  std::ofstream(cell) << text;
  const std::string base = bin("sg") + " check --config " + shell_quoted(cell) + " --poses " + shell_quoted(log_);
  const ProcessResult none = run(base + " --action pick cube_1");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("names no actions file ([cell] actions = \"FILE\"); give one with --actions"),
            std::string::npos)
      << none.err;
  const std::filesystem::path actions = dir_ / "actions.toml";
  std::ofstream(actions) << "[[action]]\nname = \"lift\"\nparams = [\"?x:cube\"]\npre = \"upright(?x)\"\n"
                            "post = \"not on_top_of(?x, _)\"\n";
  const ProcessResult given = run(base + " --actions " + shell_quoted(actions) + " --at 1.5 --action lift cube_1 --post");
  EXPECT_EQ(given.exit_code, 1) << given.err;
  EXPECT_NE(given.out.find("present, must not be: on_top_of(cube_1, _)"), std::string::npos) << given.out;
  std::ofstream(actions) << "[[action]]\nname = \"lift\"\npre = \"uprigt(?x)\"\n";
  const ProcessResult broken = run(base + " --actions " + shell_quoted(actions) + " --action lift cube_1");
  EXPECT_EQ(broken.exit_code, 2);
  EXPECT_NE(broken.err.find(actions.string() + ":3:"), std::string::npos) << broken.err;
}

TEST_F(SgCheck, HelpSaysWhatItDoes) {
  const ProcessResult r = run(bin("sg") + " check --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--action NAME [ARG...]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Exit 0 when it holds at every time"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace sg::test
