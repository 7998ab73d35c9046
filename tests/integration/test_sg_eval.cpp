// `sg eval` as a user runs it (SPEC §6): flags, output formats, cycle timing,
// exit codes, and bad input reported with its line and skipped.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "pose_log.hpp"
#include "process.hpp"

namespace sg::test {
namespace {

using io::LogFrame;
using io::LogObject;

const std::string kConfig = std::string(SG_SOURCE_CONFIG_DIR) + "/thesis_cell.toml";

LogObject cube(const std::string& id, double x, double y, double z) { return {id, "cube", {x, y, z}, {0, 0, 0, 1}, -1}; }
LogObject gripper(double x, double y, double z, bool closed) {
  return {"gripper_1", "gripper", {x, y, z}, {0, 0, 0, 1}, static_cast<std::int8_t>(closed)};
}

void write_log(const std::filesystem::path& file, const std::vector<LogFrame>& frames,
               const std::vector<std::pair<std::size_t, std::string>>& raw_lines = {}) {
  std::ofstream out(file);
  std::size_t raw = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    while (raw < raw_lines.size() && raw_lines[raw].first == i) out << raw_lines[raw++].second << "\n";
    out << io::format_frame_line(frames[i]) << "\n";
  }
  while (raw < raw_lines.size()) out << raw_lines[raw++].second << "\n";
}

ProcessResult eval(const std::filesystem::path& log, const std::string& extra = "") {
  return run(bin("sg") + " eval --config " + shell_quoted(kConfig) + " --poses " + shell_quoted(log) + " " + extra);
}

// A cube placed on another at t = 1: the stacking scene in miniature.
std::vector<LogFrame> stacking() {
  std::vector<LogFrame> frames;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * 0.01;
    LogFrame f{t, {gripper(0.4, 0.4, 0.4, false), cube("cube_2", 0, 0, 0.025)}, 0};
    f.objects.push_back(t < 1.0 ? cube("cube_1", 0.2, 0, 0.025) : cube("cube_1", 0, 0, 0.075));
    frames.push_back(f);
  }
  return frames;
}

TEST(SgEval, HelpAndUsageErrors) {
  const ProcessResult help = run(bin("sg") + " eval --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--poses"), std::string::npos);
  EXPECT_EQ(run(bin("sg") + " --help").exit_code, 0);
  const ProcessResult none = run(bin("sg") + " eval");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--poses"), std::string::npos);
  const ProcessResult typo = run(bin("sg") + " eval --pose x.jsonl");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("did you mean '--poses'"), std::string::npos) << typo.err;
  EXPECT_EQ(run(bin("sg") + " eval --poses x --format xml").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " eval --poses x --at 1,abc").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " eval --poses x --period-ms 0").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " frobnicate").exit_code, 2);
}

TEST(SgEval, ChangesInTextAndJson) {
  TempDir dir;
  write_log(dir / "log.jsonl", stacking());
  const ProcessResult text = eval(dir / "log.jsonl");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("t=0.000 + (gripper_1, open, gripper_1)\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("t=1.000 + (cube_1, stacked, cube_1)\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("t=1.000 + (cube_1, on_top_of, cube_2)\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("t=1.000 - (cube_2, graspable, cube_2)\n"), std::string::npos) << text.out;
  // Attributes of an object before its relations, objects in order of first appearance.
  EXPECT_LT(text.out.find("(cube_1, stacked, cube_1)"), text.out.find("(cube_1, on_top_of, cube_2)"));
  EXPECT_LT(text.out.find("(gripper_1, open"), text.out.find("(cube_2, upright"));

  const ProcessResult json = eval(dir / "log.jsonl", "--format json");
  ASSERT_EQ(json.exit_code, 0);
  std::istringstream lines(json.out);
  std::string line;
  std::vector<nlohmann::json> records;
  while (std::getline(lines, line)) records.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(records.size(), 2u) << json.out;
  EXPECT_EQ(records[0]["cycle"], 0);
  EXPECT_EQ(records[1]["t"], 1.0);
  EXPECT_EQ(records[1]["cycle"], 100);
  const auto added = records[1]["added"];
  EXPECT_NE(std::find(added.begin(), added.end(), nlohmann::json::array({"cube_1", "on_top_of", "cube_2"})), added.end());
  EXPECT_EQ(records[1]["removed"], nlohmann::json::parse(R"([["cube_2","graspable","cube_2"]])"));
}

TEST(SgEval, WholeGraphsAtTimes) {
  TempDir dir;
  write_log(dir / "log.jsonl", stacking());
  const ProcessResult r = eval(dir / "log.jsonl", "--at 0.5,1.5,-1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, 9), "t=-1.000\n") << "times are printed in order, before the first cycle: empty";
  const auto at15 = r.out.find("t=1.500\n");
  ASSERT_NE(at15, std::string::npos);
  const std::string after = r.out.substr(at15);
  EXPECT_NE(after.find("(cube_1, on_top_of, cube_2)"), std::string::npos);
  EXPECT_EQ(after.find("(cube_2, graspable, cube_2)"), std::string::npos);
  const std::string before = r.out.substr(0, at15);
  EXPECT_NE(before.find("t=0.500\n(gripper_1, open, gripper_1)\n(cube_2, upright, cube_2)\n(cube_2, graspable, cube_2)\n"),
            std::string::npos)
      << before;
  const ProcessResult json = eval(dir / "log.jsonl", "--at 1.5 --format json");
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["t"], 1.5);
  EXPECT_EQ(j["triplets"].size(), 7u) << json.out;
}

TEST(SgEval, EachCycleTakesTheNewestPoseOfEveryObject) {
  TempDir dir;
  // cube_1 is on cube_2 only in the frame at t = 0.004; the frame at 0.006
  // moves it away again. With P = 10 ms the cycle at 0.01 sees only the newest.
  std::vector<LogFrame> frames = {
      {0.0, {gripper(0.4, 0.4, 0.4, false), cube("cube_1", 0.2, 0, 0.025), cube("cube_2", 0, 0, 0.025)}, 0},
      {0.004, {cube("cube_1", 0, 0, 0.075)}, 0},
      {0.006, {cube("cube_1", 0.3, 0, 0.025)}, 0},
      {0.02, {cube("cube_3", 0.6, 0, 0.025)}, 0},
  };
  write_log(dir / "log.jsonl", frames);
  const ProcessResult r = eval(dir / "log.jsonl");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.find("on_top_of"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t=0.020 + (cube_3, upright, cube_3)"), std::string::npos) << r.out;
  const ProcessResult slow = eval(dir / "log.jsonl", "--period-ms 2");
  EXPECT_NE(slow.out.find("t=0.004 + (cube_1, on_top_of, cube_2)"), std::string::npos) << slow.out;
  EXPECT_NE(slow.out.find("t=0.006 - (cube_1, on_top_of, cube_2)"), std::string::npos) << slow.out;
}

TEST(SgEval, IsDeterministic) {
  TempDir dir;
  write_log(dir / "log.jsonl", stacking());
  EXPECT_EQ(eval(dir / "log.jsonl").out, eval(dir / "log.jsonl").out);
}

TEST(SgEval, BadLinesAreReportedWithTheirLineAndTheRestIsEvaluated) {
  TempDir dir;
  std::vector<LogFrame> frames = stacking();
  frames[50].objects.push_back({"cube_9", "pyramid", {1, 1, 0.025}, {0, 0, 0, 1}, -1});
  frames[60].objects.push_back({"cube_2", "cone", {0, 0, 0.025}, {0, 0, 0, 1}, -1});  // dup id in frame + wrong type
  write_log(dir / "log.jsonl", frames,
            {{3, "{\"t\": 0.025, \"objects\": [{\"id\": \"cube_1\", \"type\": \"cube\", \"p\": [NaN, 0, 0], \"q\": [0,0,0,1]}]}"},
             {5, "{\"t\": 0.045, \"objects\": [{\"id\": \"cube_1\", \"type\": \"cube\", \"p\": [0, 0, 0], \"q\": [0,0,0,0]}]}"},
             {7, "{\"t\": 0.065, \"objects\": [{\"id\": \"cube_1\", \"type\": \"cube\", \"p\": [0, 0, 0], \"q\": [0,0,0.3,0.3]}]}"},
             {9, "{\"t\": 0.085, \"objects\": [{\"id\": \"cube_1\", \"p\": [0, 0, 0], \"q\": [0,0,0,1]}]}"},
             {11, "this is not json"},
             {201, "{\"t\": 2.5, \"objects\": [{\"id\": \"cube_1\", \"type\": \"cube\", \"p\": [0, 0"}});
  const ProcessResult r = eval(dir / "log.jsonl");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Line numbers: raw line k sits before frame k, shifted by the raw lines before it.
  EXPECT_NE(r.err.find("log.jsonl:4: object 0 ('cube_1'): \"p\"[0] is not a finite number"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:7: object 0 ('cube_1'): zero quaternion"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:10: object 0 ('cube_1'): quaternion not of unit norm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:13: object 0 ('cube_1'): missing or empty \"type\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:16: not valid JSON"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:56: object 'cube_9': unknown type 'pyramid'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:66: object 3 ('cube_2'): id appears twice"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:207: not valid JSON"), std::string::npos) << r.err;
  // The scene is still evaluated correctly, and exactly as without the bad lines.
  TempDir clean;
  write_log(clean / "log.jsonl", stacking());
  EXPECT_EQ(r.out, eval(clean / "log.jsonl").out);
}

TEST(SgEval, ATypeChangeUnderAnIdIsRefused) {
  TempDir dir;
  std::vector<LogFrame> frames = stacking();
  frames[120].objects[1].type = "cone";  // cube_2 claims to be a cone
  write_log(dir / "log.jsonl", frames);
  const ProcessResult r = eval(dir / "log.jsonl");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("log.jsonl:121: object 'cube_2': type 'cone', but it was 'cube' before"), std::string::npos) << r.err;
}

TEST(SgEval, BadConfigsAndFilesExitTwoWithTheReason) {
  TempDir dir;
  write_log(dir / "log.jsonl", stacking());
  const ProcessResult missing_log = eval(dir / "nope.jsonl");
  EXPECT_EQ(missing_log.exit_code, 2);
  EXPECT_NE(missing_log.err.find("nope.jsonl"), std::string::npos);

  std::string text = slurp(kConfig);
  text.replace(text.find("edge_m = 0.05"), 13, "edge_m = oops");
  std::ofstream(dir / "broken.toml") << text;
  const ProcessResult broken = run(bin("sg") + " eval --config " + shell_quoted(dir / "broken.toml") + " --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(broken.exit_code, 2);
  EXPECT_NE(broken.err.find("broken.toml:"), std::string::npos) << broken.err;
  EXPECT_EQ(broken.out, "");

  const ProcessResult no_config = run(bin("sg") + " eval --config /nonexistent.toml --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(no_config.exit_code, 2);
  EXPECT_NE(no_config.err.find("/nonexistent.toml"), std::string::npos);
}

TEST(SgEval, TheDefaultConfigIsTheThesisCell) {
  TempDir dir;
  write_log(dir / "log.jsonl", stacking());
  const ProcessResult r = run(bin("sg") + " eval --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, eval(dir / "log.jsonl").out);
}

}  // namespace
}  // namespace sg::test
