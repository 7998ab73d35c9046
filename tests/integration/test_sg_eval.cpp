// `sg eval` as a user runs it (docs/CLI.md): flags, output formats, cycle timing
// (exact, from any origin of time), exit codes, and bad input reported with
// its line and skipped.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <algorithm>
#include <array>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sg/io/pose_log.hpp"
#include "process.hpp"
#include "thesis_text.hpp"
#include "sg/io/time_text.hpp"

namespace sg::test {
namespace {

using io::LogFrame;
using io::LogObject;

// The thesis cell's rules decided at once (no declared noise, no dwell): the
// tests of sg eval's own mechanics. The cell as shipped is tested below.
const std::string kConfig = immediate_thesis_file().string();
const std::string kShipped = std::string(SG_SOURCE_CONFIG_DIR) + "/thesis_cell.toml";

constexpr std::int64_t kMs = 1'000'000;  // ns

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
    LogFrame f{k * 10 * kMs, {gripper(0.4, 0.4, 0.4, false), cube("cube_2", 0, 0, 0.025)}, 0};
    f.objects.push_back(k < 100 ? cube("cube_1", 0.2, 0, 0.025) : cube("cube_1", 0, 0, 0.075));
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

TEST(SgEval, HelpNamesEveryOptionAndABadOneIsNamed) {
  const ProcessResult help = run(bin("sg") + " eval --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(help.err.empty()) << help.err;
  for (const char* option : {"--config", "--poses", "--period-ms", "--at", "--format", "--help"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option << " in:\n" << help.out;
  }
  EXPECT_NE(help.out.find("Exit 0 on success, 2 on bad arguments"), std::string::npos) << help.out;
  // Each bad value names the tool and the option; a misspelt option beats
  // the required --poses it leaves out.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--poses x --format xml", "sg eval: --format: must be text or json, not 'xml'"},
      {"--poses x --at 1,abc", "sg eval: --at: "},
      {"--poses x --period-ms 0", "sg eval: --period-ms: "},
      {"--poses x --period-ms", "sg eval: --period-ms needs a value"},
      {"--pose x --priod-ms 1", "sg eval: unknown option '--pose' (did you mean '--poses'?)"},
      {"--poses x --fromat json", "did you mean '--format'"},
      {"x.jsonl", "sg eval: unexpected argument 'x.jsonl'"},
  };
  for (const auto& [args, message] : cases) {
    const ProcessResult r = run(bin("sg") + " eval " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": expected '" << message << "' in:\n" << r.err;
  }
}

// The sg front: the first argument names the command, or sg says which it
// could have meant; its own help lists every command.
TEST(SgEval, TheFrontChoosesTheCommandOrSaysWhy) {
  const ProcessResult help = run(bin("sg") + " --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* command : {"eval", "echo", "dot", "record", "replay", "status", "plugin-check"}) {
    EXPECT_NE(help.out.find(command), std::string::npos) << command << " in:\n" << help.out;
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "sg: a command is required"},
      {" evl", "sg: unknown command 'evl' (did you mean 'eval'?)"},
      {" --foo eval", "sg: unknown option '--foo'"},
      {" status --onec", "sg status: unknown option '--onec' (did you mean '--once'?)"},
  };
  for (const auto& [args, message] : cases) {
    const ProcessResult r = run(bin("sg") + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": expected '" << message << "' in:\n" << r.err;
  }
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
      {0, {gripper(0.4, 0.4, 0.4, false), cube("cube_1", 0.2, 0, 0.025), cube("cube_2", 0, 0, 0.025)}, 0},
      {4 * kMs, {cube("cube_1", 0, 0, 0.075)}, 0},
      {6 * kMs, {cube("cube_1", 0.3, 0, 0.025)}, 0},
      {20 * kMs, {cube("cube_3", 0.6, 0, 0.025)}, 0},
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

TEST(SgEval, ABandTooNarrowForTheDeclaredNoiseIsWarnedAndTheRunGoesOn) {
  TempDir dir;
  write_log(dir / "log.jsonl", stacking());
  {
    std::ofstream(dir / "noisy.toml") << immediate_thesis_text() << "\n[noise]\nposition_m = 0.003\n[filter]\nenabled = false\n";
  }
  const ProcessResult r = run(bin("sg") + " eval --config " + shell_quoted(dir / "noisy.toml") + " --poses " +
                              shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("sg eval: warning: " + (dir / "noisy.toml").string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("contact_gap_m: the hysteresis band"), std::string::npos) << r.err;
  EXPECT_EQ(eval(dir / "log.jsonl").err.find("warning"), std::string::npos);
}

// A plugin whose evaluate fails is named with its relation, the object and
// the time of the first failure, as sg plugin-check names it; a plugin whose
// relation no table admits is warned of at load.
TEST(SgEval, APluginErrorIsNamedAndAnUnadmittedRelationWarned) {
  TempDir dir;
  const std::string cell = std::string("[types.ball]\nshape = \"sphere\"\nradius_m = 0.03\n\n") +
                           "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n\n[plugins]\nsearch_path = [\"" +
                           SG_TEST_PLUGIN_DIR + "\"]\n\n[[plugin]]\nname = \"fake_evaluate_error\"\n\n";
  std::ofstream(dir / "cell.toml") << cell << "[tables.attributes]\nball = [\"round\"]\ncube = [\"round\"]\n";
  std::ofstream(dir / "bare.toml") << cell;
  std::vector<LogFrame> frames;
  for (int k = 0; k <= 20; ++k) {
    LogFrame f{k * 10 * kMs, {cube("cube_1", 0, 0, 0.025)}, 0};
    if (k >= 5) f.objects.push_back({"ball_7", "ball", {0.2, 0, 0.03 + 0.01 * k}, {0, 0, 0, 1}, -1});
    frames.push_back(f);
  }
  write_log(dir / "log.jsonl", frames);
  const ProcessResult r =
      run(bin("sg") + " eval --config " + shell_quoted(dir / "cell.toml") + " --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(cube_1, round, cube_1)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find(" plugin errors"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sg eval: the first plugin error, at t = 0.05 s: plugin 'fake_evaluate_error' (relation "
                       "'round') on ball_7: evaluate returned -3 (SG_ERR_STATE)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;

  const ProcessResult bare =
      run(bin("sg") + " eval --config " + shell_quoted(dir / "bare.toml") + " --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(bare.exit_code, 0) << bare.err;
  EXPECT_EQ(bare.out, "") << "nothing admitted, nothing evaluated";
  EXPECT_NE(bare.err.find("sg eval: warning: " + (dir / "bare.toml").string() +
                          ":13: plugin 'fake_evaluate_error' decides 'round', which no row of the admissible tables "
                          "names"),
            std::string::npos)
      << bare.err;
  std::ofstream(dir / "strict.toml") << "[cell]\nstrict = true\n\n" << cell;
  const ProcessResult strict =
      run(bin("sg") + " eval --config " + shell_quoted(dir / "strict.toml") + " --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(strict.exit_code, 2) << strict.err;
  EXPECT_NE(strict.err.find("cell.strict = true: 1 warning is an error"), std::string::npos) << strict.err;
}

TEST(SgEval, TheDefaultConfigIsTheThesisCell) {
  TempDir dir;
  write_log(dir / "log.jsonl", stacking());
  const ProcessResult r = run(bin("sg") + " eval --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const ProcessResult shipped =
      run(bin("sg") + " eval --config " + shell_quoted(kShipped) + " --poses " + shell_quoted(dir / "log.jsonl"));
  EXPECT_EQ(r.out, shipped.out);
  EXPECT_NE(r.out, eval(dir / "log.jsonl").out) << "the shipped cell has its dwell";
}

// ---------------------------------------------------------------- times
// A log recorded from a real cell carries Unix epoch times (t ~ 1.7e9 s,
// where doubles are 2.4e-7 s apart); sg eval must treat it exactly as the
// same log starting at 0.

// Offsets of the logs below: 0; an epoch time to the nanosecond; a negative
// one; and one whose frames all fall between two doubles of their size.
const char* const kOffsets[] = {"0", "1700000000.123456789", "-1699999999.9999999", "1700000000.0000001"};

std::int64_t ns_of(const std::string& seconds) {
  const io::ParsedTime t = io::parse_time_ns(seconds);
  EXPECT_TRUE(t.ok()) << seconds;
  return t.ns;
}

const std::array<double, 4> kUpright = {0, 0, 0, 1};
const std::array<double, 4> kOnItsSide = {0.7071067811865476, 0, 0, 0.7071067811865476};

LogObject cube_turned(bool on_its_side) { return {"cube_1", "cube", {0.2, 0, 0.025}, on_its_side ? kOnItsSide : kUpright, -1}; }

// Frames every 10 ms from `offset_ns`: the gripper parked, cube_1 turned on
// its side at the frames in `side` and upright at the others.
std::vector<LogFrame> turning_cube(std::int64_t offset_ns, int frames, const std::function<bool(int)>& side) {
  std::vector<LogFrame> out;
  for (int k = 0; k < frames; ++k) {
    out.push_back({offset_ns + k * 10 * kMs, {gripper(0.4, 0.4, 0.4, false), cube_turned(side(k))}, 0});
  }
  return out;
}

// A change record of --format json, with "t" as its text.
struct ChangeRecord {
  std::string t;
  std::uint64_t cycle = 0;
  nlohmann::json added, removed;
};

std::vector<ChangeRecord> change_records(const ProcessResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<ChangeRecord> out;
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    const std::string key = "{\"t\": ";
    EXPECT_EQ(line.compare(0, key.size(), key), 0) << line;
    out.push_back({line.substr(key.size(), line.find(',') - key.size()), j["cycle"], j["added"], j["removed"]});
  }
  return out;
}

bool has(const nlohmann::json& list, const std::string& s, const std::string& r, const std::string& o) {
  return std::find(list.begin(), list.end(), nlohmann::json::array({s, r, o})) != list.end();
}

TEST(SgEvalTimes, EpochStampedLogsGiveTheSameChangesAtTheSameCyclesAsAtZero) {
  TempDir dir;
  // The stacking scene as sg-sim writes it, and a cube turning every 50 ms
  // (a change in every fifth frame, at every phase of the frame grid).
  const ProcessResult sim = run(bin("sg-sim") + " --scenario " +
                                shell_quoted(std::string(SG_SOURCE_CONFIG_DIR) + "/scenarios/thesis_test1_stacking.toml") +
                                " --out " + shell_quoted(dir / "stacking.jsonl"));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::vector<io::LogIssue> issues;
  const Expected<std::vector<LogFrame>> stacking_frames = io::read_pose_log(dir / "stacking.jsonl", issues);
  ASSERT_TRUE(stacking_frames && issues.empty());
  const std::vector<LogFrame> turning = turning_cube(0, 201, [](int k) { return (k / 5) % 2 == 1; });

  for (const auto& [name, log] : {std::pair{std::string("stacking"), stacking_frames.value()},
                                  std::pair{std::string("turning"), turning}}) {
    for (const std::int64_t period_ms : {1, 10, 25}) {
      const std::string period = " --period-ms " + std::to_string(period_ms) + " --format json";
      std::vector<ChangeRecord> at_zero;
      for (const char* offset : kOffsets) {
        const std::int64_t offset_ns = ns_of(offset);
        std::vector<LogFrame> shifted = log;
        for (LogFrame& f : shifted) f.t_ns += offset_ns;
        const std::string file = name + "_" + std::to_string(period_ms) + "_" + offset + ".jsonl";
        write_log(dir / file, shifted);
        const std::vector<ChangeRecord> records = change_records(eval(dir / file, period));
        const std::string what = name + " at offset " + offset + ", period " + std::to_string(period_ms) + " ms";
        if (std::string_view(offset) == "0") {
          at_zero = records;
          ASSERT_GE(at_zero.size(), name == "turning" ? 40u : 7u) << what;
          continue;
        }
        ASSERT_EQ(records.size(), at_zero.size()) << what;
        for (std::size_t i = 0; i < records.size(); ++i) {
          EXPECT_EQ(records[i].cycle, at_zero[i].cycle) << what << ", record " << i;
          EXPECT_EQ(records[i].added, at_zero[i].added) << what << ", record " << i;
          EXPECT_EQ(records[i].removed, at_zero[i].removed) << what << ", record " << i;
          // t = offset + cycle * P, exactly, as text.
          EXPECT_EQ(records[i].t, io::exact_seconds_text(offset_ns + static_cast<std::int64_t>(records[i].cycle) *
                                                                         period_ms * kMs))
              << what << ", record " << i;
        }
      }
    }
  }
  // What that text is, spelled out: the stacking scene's first grasp at 5 s.
  std::vector<LogFrame> shifted = stacking_frames.value();
  for (LogFrame& f : shifted) f.t_ns += ns_of("1700000000.123456789");
  write_log(dir / "epoch.jsonl", shifted);
  const std::vector<ChangeRecord> records = change_records(eval(dir / "epoch.jsonl", "--format json"));
  ASSERT_GE(records.size(), 2u);
  EXPECT_EQ(records[1].t, "1700000005.123456789");
  EXPECT_EQ(records[1].cycle, 500u);
  const ProcessResult text = eval(dir / "epoch.jsonl");
  EXPECT_NE(text.out.find("t=1700000005.123 + (gripper_1, closed, gripper_1)\n"), std::string::npos) << text.out;
}

TEST(SgEvalTimes, AFrameExactlyAtACycleTimeIsConsumedInThatCycle) {
  TempDir dir;
  for (const char* offset : kOffsets) {
    // A turn at every third frame: each is due at its own cycle, k * 10 ms.
    write_log(dir / "log.jsonl", turning_cube(ns_of(offset), 61, [](int k) { return (k / 3) % 2 == 1; }));
    for (const int period_ms : {1, 10}) {
      const std::vector<ChangeRecord> records =
          change_records(eval(dir / "log.jsonl", "--format json --period-ms " + std::to_string(period_ms)));
      ASSERT_EQ(records.size(), 21u) << offset;  // the first cycle, and 20 turns
      for (std::size_t i = 1; i < records.size(); ++i) {
        EXPECT_EQ(records[i].cycle, i * 3 * 10 / static_cast<std::size_t>(period_ms))
            << "offset " << offset << ", period " << period_ms << " ms, turn " << i;
      }
    }
  }
}

TEST(SgEvalTimes, TwoChangesOneCycleApartAreNotMerged) {
  TempDir dir;
  for (const char* offset : kOffsets) {
    // On its side for one frame only, at every tenth frame: a cycle of 10 ms
    // sees it, the next one sees it gone.
    write_log(dir / "log.jsonl", turning_cube(ns_of(offset), 101, [](int k) { return k % 10 == 5; }));
    const std::vector<ChangeRecord> records = change_records(eval(dir / "log.jsonl", "--format json --period-ms 10"));
    ASSERT_EQ(records.size(), 21u) << offset;
    for (std::size_t i = 1; i < records.size(); i += 2) {
      const std::uint64_t turned = 10 * (i / 2) + 5;
      EXPECT_EQ(records[i].cycle, turned) << offset;
      EXPECT_TRUE(has(records[i].removed, "cube_1", "upright", "cube_1")) << offset << " cycle " << turned;
      EXPECT_EQ(records[i + 1].cycle, turned + 1) << offset;
      EXPECT_TRUE(has(records[i + 1].added, "cube_1", "upright", "cube_1")) << offset << " cycle " << turned + 1;
    }
  }
}

TEST(SgEvalTimes, TheLastFrameIsNeverDropped) {
  TempDir dir;
  for (const char* offset : kOffsets) {
    const std::int64_t offset_ns = ns_of(offset);
    // On the grid: the last frame, at 1 s, turns the cube.
    write_log(dir / "log.jsonl", turning_cube(offset_ns, 101, [](int k) { return k == 100; }));
    std::vector<ChangeRecord> records = change_records(eval(dir / "log.jsonl", "--format json --period-ms 10"));
    ASSERT_EQ(records.size(), 2u) << offset;
    EXPECT_EQ(records[1].cycle, 100u) << offset;
    EXPECT_EQ(records[1].t, io::exact_seconds_text(offset_ns + 1000 * kMs)) << offset;
    // Off the grid: the last frame 15 ms after the one before it is taken
    // by the cycle after it, at 20 ms.
    std::vector<LogFrame> frames = turning_cube(offset_ns, 2, [](int k) { return k == 1; });
    frames[1].t_ns = offset_ns + 15 * kMs;
    write_log(dir / "off_grid.jsonl", frames);
    const ProcessResult r = eval(dir / "off_grid.jsonl", "--format json --period-ms 10");
    records = change_records(r);
    ASSERT_EQ(records.size(), 2u) << offset << "\n" << r.out;
    EXPECT_EQ(records[1].cycle, 2u) << offset;
    EXPECT_TRUE(has(records[1].removed, "cube_1", "upright", "cube_1")) << offset;
    EXPECT_NE(r.err.find("3 cycles of 10 ms"), std::string::npos) << r.err;
  }
}

TEST(SgEvalTimes, AtExactlyAFramesTimeShowsTheGraphAfterThatFrame) {
  TempDir dir;
  for (const char* offset : kOffsets) {
    const std::int64_t offset_ns = ns_of(offset);
    // The cube lies on its side in the frames 10..19, 30..39, ...
    write_log(dir / "log.jsonl", turning_cube(offset_ns, 101, [](int k) { return (k / 10) % 2 == 1; }));
    std::string at;
    std::vector<bool> on_its_side;
    for (int k = 10; k <= 100; k += 10) {
      at += (at.empty() ? "" : ",") + io::exact_seconds_text(offset_ns + k * 10 * kMs);
      on_its_side.push_back((k / 10) % 2 == 1);
    }
    const ProcessResult r = eval(dir / "log.jsonl", "--format json --at " + at);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream lines(r.out);
    std::string line;
    std::size_t i = 0;
    for (; std::getline(lines, line); ++i) {
      ASSERT_LT(i, on_its_side.size()) << r.out;
      const auto j = nlohmann::json::parse(line);
      const std::int64_t t_ns = offset_ns + static_cast<std::int64_t>(i + 1) * 100 * kMs;
      EXPECT_EQ(line.substr(0, line.find(',')), "{\"t\": " + io::exact_seconds_text(t_ns)) << line;
      EXPECT_EQ(has(j["triplets"], "cube_1", "upright", "cube_1"), !on_its_side[i])
          << "offset " << offset << ", --at " << io::exact_seconds_text(t_ns) << ": the graph before that frame";
    }
    EXPECT_EQ(i, on_its_side.size()) << r.out;
  }
}

TEST(SgEvalTimes, ThePeriodAndTheTimesOfTheCommandLineAreExact) {
  TempDir dir;
  write_log(dir / "log.jsonl", turning_cube(ns_of("1700000000.0000001"), 11, [](int k) { return k >= 7; }));
  // 0.7 ms is no double; 100 cycles of it are exactly 70 ms.
  for (const char* period : {"0.7", "7e-1", "0.0007e3"}) {
    const std::vector<ChangeRecord> records =
        change_records(eval(dir / "log.jsonl", std::string("--format json --period-ms ") + period));
    ASSERT_EQ(records.size(), 2u) << period;
    EXPECT_EQ(records[1].cycle, 100u) << period;
    EXPECT_EQ(records[1].t, "1700000000.0700001") << period;
  }
  EXPECT_EQ(eval(dir / "log.jsonl", "--period-ms 0.0000001").exit_code, 2) << "below a nanosecond";
  EXPECT_EQ(eval(dir / "log.jsonl", "--at 1e300").exit_code, 2);
  EXPECT_NE(run(bin("sg") + " eval --help").out.find("rounded to the nanosecond"), std::string::npos);
}

// ---------------------------------------------------------------- objects that leave
// A frame's "removed" ids leave the cell (docs/SEMANTICS.md "Objects that
// leave"): their triplets go, their neighbours' derived attributes follow,
// and the id may come back as a new object of any type. The graph after a
// removal is the graph of a cell that never held the object.

LogObject cone(const std::string& id, double x, double y, double z) { return {id, "cone", {x, y, z}, {0, 0, 0, 1}, -1}; }

// The whole graph at time t, as a sorted list (the stable order follows
// appearance, which differs between a log and its reference).
std::vector<std::string> graph_at(const std::filesystem::path& log, const std::string& t) {
  const ProcessResult r = eval(log, "--format json --at " + t);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> out;
  const nlohmann::json graph = nlohmann::json::parse(r.out);
  for (const auto& triplet : graph["triplets"]) out.push_back(triplet.dump());
  std::sort(out.begin(), out.end());
  return out;
}

// A tower cube_1 on cube_2 on cube_3 and a parked gripper; each frame
// restates every pose given (as a camera would), except those left out.
LogFrame tower_frame(std::int64_t t_ns, bool with_cube_2) {
  LogFrame f{t_ns, {gripper(0.4, 0.4, 0.4, false), cube("cube_3", 0, 0, 0.025)}, 0};
  if (with_cube_2) f.objects.push_back(cube("cube_2", 0, 0, 0.075));
  f.objects.push_back(cube("cube_1", 0, 0, 0.125));
  return f;
}

TEST(SgEvalLeave, TheMiddleOfATowerLeavesAndTheGraphIsThatOfACellWithoutIt) {
  TempDir dir;
  std::vector<LogFrame> frames;
  for (int k = 0; k <= 200; ++k) frames.push_back(tower_frame(k * 10 * kMs, k < 100));
  frames[100].removed = {"cube_2"};
  write_log(dir / "log.jsonl", frames);
  const ProcessResult r = eval(dir / "log.jsonl");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("removed"), std::string::npos) << r.err;
  for (const char* line : {"t=1.000 - (cube_2, on_top_of, cube_3)", "t=1.000 - (cube_1, on_top_of, cube_2)",
                           "t=1.000 - (cube_2, upright, cube_2)", "t=1.000 - (cube_1, stacked, cube_1)"}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
  // Every change falls at the removal's cycle; after it the graph is that of
  // the same cell without cube_2, derived attributes included (cube_3 is
  // free on top now).
  EXPECT_EQ(r.out.find("t=1.010"), std::string::npos) << r.out;
  std::vector<LogFrame> without;
  for (int k = 0; k <= 200; ++k) without.push_back(tower_frame(k * 10 * kMs, false));
  write_log(dir / "without.jsonl", without);
  EXPECT_EQ(graph_at(dir / "log.jsonl", "1.5"), graph_at(dir / "without.jsonl", "1.5"));
  EXPECT_NE(graph_at(dir / "log.jsonl", "0.5"), graph_at(dir / "without.jsonl", "0.5")) << "the test can fail";
}

TEST(SgEvalLeave, TheHeldObjectLeavesAndTheGripperHoldsNothing) {
  TempDir dir;
  std::vector<LogFrame> frames;
  for (int k = 0; k <= 100; ++k) {
    LogFrame f{k * 10 * kMs, {gripper(0, 0, 0.2, true)}, 0};
    if (k < 50) f.objects.push_back(cube("cube_1", 0, 0, 0.2));
    f.objects.push_back(cube("cube_2", 0.3, 0, 0.025));
    frames.push_back(f);
  }
  frames[50].removed = {"cube_1"};
  frames[50].objects[0].closed = -1;  // the flag given before holds
  write_log(dir / "log.jsonl", frames);
  const ProcessResult r = eval(dir / "log.jsonl");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("t=0.000 + (gripper_1, holding, cube_1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t=0.500 - (gripper_1, holding, cube_1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t=0.500 - (cube_1, held, cube_1)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("(gripper_1, closed, gripper_1)", r.out.find("t=0.500")), std::string::npos)
      << "the gripper stays closed: a pose without \"closed\" keeps the flag\n" << r.out;
  const std::vector<std::string> after = graph_at(dir / "log.jsonl", "0.8");
  EXPECT_NE(std::find(after.begin(), after.end(), R"(["gripper_1","closed","gripper_1"])"), after.end());
  for (const std::string& t : after) EXPECT_EQ(t.find("cube_1"), std::string::npos) << t;
}

// cube_1 leaves and its id comes back as a cone at 0.5 s, in four ways: in a
// later cycle, in a later frame of the same cycle, in the same frame, and
// with no pose of it before the removal in that cycle. Each ends with the
// graph of a cell where cube_1 was a cone from the start.
TEST(SgEvalLeave, AnIdComesBackAsAnotherTypeInALaterCycleOrTheSameOne) {
  TempDir dir;
  const auto base = [](std::int64_t t_ns) {
    return LogFrame{t_ns, {gripper(0.4, 0.4, 0.4, false), cube("cube_2", 0.3, 0, 0.025)}, 0};
  };
  std::vector<LogFrame> reference;
  for (int k = 0; k <= 100; ++k) {
    reference.push_back(base(k * 10 * kMs));
    reference.back().objects.push_back(cone("cube_1", 0, 0.3, 0.025));
  }
  write_log(dir / "reference.jsonl", reference);
  const std::vector<std::string> expected = graph_at(dir / "reference.jsonl", "0.9");
  ASSERT_NE(std::find(expected.begin(), expected.end(), R"(["cube_1","upright","cube_1"])"), expected.end());

  struct Way {
    const char* name;
    std::int64_t removed_at, back_at;  // ns
  };
  for (const Way way : {Way{"a later cycle", 500 * kMs, 510 * kMs}, Way{"a later frame of the cycle", 503 * kMs, 506 * kMs},
                        Way{"the same frame", 505 * kMs, 505 * kMs}}) {
    std::vector<LogFrame> frames;
    for (int k = 0; k < 50; ++k) {
      frames.push_back(base(k * 10 * kMs));
      frames.back().objects.push_back(cube("cube_1", 0, 0.3, 0.025));
    }
    LogFrame gone = base(way.removed_at);
    gone.removed = {"cube_1"};
    if (way.back_at == way.removed_at) gone.objects.push_back(cone("cube_1", 0, 0.3, 0.025));
    frames.push_back(gone);
    for (std::int64_t t = way.back_at; t <= 1000 * kMs; t += 10 * kMs) {
      if (t == way.removed_at) continue;
      frames.push_back(base(t));
      frames.back().objects.push_back(cone("cube_1", 0, 0.3, 0.025));
    }
    write_log(dir / "log.jsonl", frames);
    const ProcessResult r = eval(dir / "log.jsonl");
    ASSERT_EQ(r.exit_code, 0) << way.name;
    EXPECT_EQ(r.err.find("but it was"), std::string::npos) << way.name << ": the id is free again\n" << r.err;
    EXPECT_EQ(r.err.find("removed"), std::string::npos) << way.name << "\n" << r.err;
    EXPECT_EQ(graph_at(dir / "log.jsonl", "0.9"), expected) << way.name;
    EXPECT_NE(r.out.find(" - (cube_1, graspable, cube_1)"), std::string::npos) << way.name << "\n" << r.out;
  }
  // Posed and removed within one cycle, having never been in the cell: it
  // never enters, and nothing is reported.
  std::vector<LogFrame> fleeting = {base(0), base(2 * kMs), base(20 * kMs)};
  fleeting[1].objects.push_back(cube("cube_1", 0, 0.3, 0.025));
  fleeting.insert(fleeting.begin() + 2, LogFrame{4 * kMs, {}, 0, {"cube_1"}});
  write_log(dir / "fleeting.jsonl", fleeting);
  const ProcessResult r = eval(dir / "fleeting.jsonl");
  EXPECT_EQ(r.out.find("cube_1"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("removed"), std::string::npos) << r.err;
}

TEST(SgEvalLeave, ARemovalOfAnIdNotInTheCellIsReportedWithItsLine) {
  TempDir dir;
  std::vector<LogFrame> frames;
  for (int k = 0; k <= 30; ++k) frames.push_back(tower_frame(k * 10 * kMs, true));
  frames[10].removed = {"cube_9"};                 // never there
  frames[20].removed = {"cube_2"};                 // there: fine
  frames[20].objects.erase(frames[20].objects.begin() + 2);
  for (int k = 21; k <= 30; ++k) frames[k].objects.erase(frames[k].objects.begin() + 2);
  frames[25].removed = {"cube_2"};                 // a second time
  write_log(dir / "log.jsonl", frames, {{5, R"({"t": 0.045, "objects": [], "removed": [3]})"}});
  const ProcessResult r = eval(dir / "log.jsonl");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("log.jsonl:6: \"removed\"[0] is not an id"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:12: removed 'cube_9' is not in the cell; removal ignored"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("log.jsonl:27: removed 'cube_2' is not in the cell"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("log.jsonl:22:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("3 input issues"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("t=0.200 - (cube_1, on_top_of, cube_2)"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace sg::test
