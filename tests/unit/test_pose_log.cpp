// The pose-log format (docs/SEMANTICS.md "Pose log"): good lines, and every
// kind of bad line, reported with its line number and skipped without losing
// the rest; removals; the frames of one cycle merged as the service merges
// them.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "sg/io/cycle_input.hpp"
#include "sg/io/pose_log.hpp"

namespace sg::io {
namespace {

std::vector<LogIssue> issues;

std::optional<LogFrame> parse(std::string_view line, std::uint32_t line_no = 7) {
  issues.clear();
  return parse_frame_line(line, line_no, issues);
}

bool issue_says(std::string_view words) {
  for (const LogIssue& i : issues) {
    if (i.message.find(words) != std::string::npos) return true;
  }
  return false;
}

TEST(PoseLog, ReadsTheSpecExample) {
  const auto f = parse(
      R"({"t": 1.25, "objects": [{"id": "gripper_1", "type": "gripper", "p": [0.1, 0.0, 0.3], "q": [0, 0, 0, 1], "closed": false}, {"id": "cube_1", "type": "cube", "p": [0.1, 0.0, 0.025], "q": [0, 0, 0, 1]}]})");
  ASSERT_TRUE(f);
  EXPECT_TRUE(issues.empty());
  EXPECT_EQ(f->t_ns, 1'250'000'000);
  ASSERT_EQ(f->objects.size(), 2u);
  EXPECT_EQ(f->objects[0].id, "gripper_1");
  EXPECT_EQ(f->objects[0].closed, 0);
  EXPECT_EQ(f->objects[1].closed, -1) << "no flag given";
  EXPECT_DOUBLE_EQ(f->objects[1].p[2], 0.025);
  EXPECT_EQ(f->line, 7u);
}

TEST(PoseLog, WriterAndReaderRoundTrip) {
  LogFrame frame;
  frame.t_ns = 3'500'000'000;
  frame.objects.push_back({"gripper_1", "gripper", {0.1, -0.2, 0.3}, {0, 0, 0, 1}, 1});
  frame.objects.push_back({"cube \"odd\" id", "cube", {0.123456, 0, 0.025}, {0, 0, 0.7071067812, 0.7071067812}, -1});
  const auto back = parse(format_frame_line(frame));
  ASSERT_TRUE(back);
  EXPECT_TRUE(issues.empty());
  ASSERT_EQ(back->objects.size(), 2u);
  EXPECT_EQ(back->objects[1].id, "cube \"odd\" id");
  EXPECT_EQ(back->objects[0].closed, 1);
  EXPECT_NEAR(back->objects[1].p[0], 0.123456, 1e-9);
  EXPECT_NEAR(back->objects[1].q[3], 0.7071067812, 1e-8);
}

// A real cell's log carries Unix epoch times (t ~ 1.7e9 s), where doubles
// are 2.4e-7 s apart: "t" is taken from the number's text, exactly.
TEST(PoseLog, TIsReadFromItsTextToTheNanosecond) {
  struct Case {
    const char* t;
    std::int64_t t_ns;
  } cases[] = {
      {"1700000000.123456789", 1'700'000'000'123'456'789},
      {"1700000000.000000001", 1'700'000'000'000'000'001},
      {"1.7e9", 1'700'000'000'000'000'000},
      {"17e-1", 1'700'000'000},
      {"-1699999999.9999999", -1'699'999'999'999'999'900},
      {"1700000000", 1'700'000'000'000'000'000},
      {"-0", 0},
      {"1700000000.1234567891", 1'700'000'000'123'456'789},  // 10 decimals: the nearest ns
  };
  for (const Case& c : cases) {
    const auto f = parse(std::string(R"({"t": )") + c.t + R"(, "objects": []})");
    ASSERT_TRUE(f) << c.t << ": " << (issues.empty() ? "" : issues[0].message);
    EXPECT_EQ(f->t_ns, c.t_ns) << c.t;
  }
  // Only the frame's own "t" counts, and a repeated key keeps the last value
  // (as for every other key).
  auto f = parse(R"({"objects": [{"id": "c", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 1], "t": 5}], "t": 1.5})");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->t_ns, 1'500'000'000);
  f = parse(R"({"t": 1, "objects": [], "t": 1700000000.5})");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->t_ns, 1'700'000'000'500'000'000);
  EXPECT_FALSE(parse(R"({"t": {"s": 1}, "objects": []})"));
  EXPECT_TRUE(issue_says("\"t\""));
  EXPECT_FALSE(parse(R"({"t": "1.5", "objects": []})"));
  EXPECT_TRUE(issue_says("\"t\""));
}

TEST(PoseLog, ATimeBeyondInt64NanosecondsIsRefusedWithTheReason) {
  for (const char* t : {"1e300", "9223372036.854775808", "-9.3e9", "18446744073709551615"}) {
    EXPECT_FALSE(parse(std::string(R"({"t": )") + t + R"(, "objects": []})", 4)) << t;
    ASSERT_EQ(issues.size(), 1u) << t;
    EXPECT_EQ(issues[0].line, 4u);
    EXPECT_TRUE(issue_says(std::string("\"t\": ") + t + " is out of range")) << issues[0].message;
    EXPECT_TRUE(issue_says("frame skipped")) << issues[0].message;
  }
}

TEST(PoseLog, WriterAndReaderKeepTheNanosecondExactly) {
  const std::int64_t times[] = {0,
                                1,
                                -1,
                                10'000'000,
                                1'700'000'000'123'456'789,
                                1'700'000'000'000'000'100,  // between two doubles of that size
                                -1'699'999'999'999'999'900,
                                std::numeric_limits<std::int64_t>::min(),
                                std::numeric_limits<std::int64_t>::max()};
  for (const std::int64_t t_ns : times) {
    LogFrame frame;
    frame.t_ns = t_ns;
    frame.objects.push_back({"cube_1", "cube", {0.1, 0.2, 0.025}, {0, 0, 0, 1}, -1});
    const std::string line = format_frame_line(frame);
    const auto back = parse(line);
    ASSERT_TRUE(back) << line;
    EXPECT_EQ(back->t_ns, t_ns) << line;
  }
  LogFrame frame;
  frame.t_ns = 1'700'000'000'123'456'789;
  EXPECT_EQ(format_frame_line(frame), R"({"t": 1700000000.123456789, "objects": []})");
  frame.t_ns = 10'000'000;
  EXPECT_EQ(format_frame_line(frame), R"({"t": 0.01, "objects": []})") << "the fewest decimals";
  frame.t_ns = 2'000'000'000;
  EXPECT_EQ(format_frame_line(frame), R"({"t": 2.0, "objects": []})");
}

// A recorder writes what it was sent, however large: no number may be cut
// short and no line left unreadable (a fixed buffer once truncated these).
TEST(PoseLog, WriterKeepsHugeNumbersWhole) {
  LogFrame frame;
  frame.t_ns = std::numeric_limits<std::int64_t>::max();
  frame.objects.push_back({"cube_1", "cube", {1e300, -1.7e308, 3.25}, {0, 0, 0.6, 0.8}, -1});
  frame.objects.push_back({"cube_2", "cube", {0.5, 0.25, 0.125}, {0, 0, 0, 1}, 0});
  const std::string line = format_frame_line(frame);
  const auto back = parse(line);
  ASSERT_TRUE(back) << line;
  EXPECT_TRUE(issues.empty()) << issues.front().message;
  ASSERT_EQ(back->objects.size(), 2u);
  EXPECT_EQ(back->t_ns, std::numeric_limits<std::int64_t>::max());
  EXPECT_DOUBLE_EQ(back->objects[0].p[0], 1e300);
  EXPECT_DOUBLE_EQ(back->objects[0].p[1], -1.7e308);
  EXPECT_DOUBLE_EQ(back->objects[0].q[3], 0.8);
  EXPECT_DOUBLE_EQ(back->objects[1].p[2], 0.125);
  EXPECT_EQ(back->objects[1].closed, 0);
}

// A recorder that was sent NaN or infinity writes them as the readers of
// the format expect them, so that reading back skips that object only.
TEST(PoseLog, WriterWritesNonFiniteNumbersSoOnlyTheirObjectIsSkipped) {
  LogFrame frame;
  frame.t_ns = 2'000'000'000;
  frame.objects.push_back({"cube_1", "cube", {std::nan(""), 0, 0}, {0, 0, 0, 1}, -1});
  frame.objects.push_back({"cube_2", "cube", {0, -INFINITY, 0}, {0, 0, 0, 1}, -1});
  frame.objects.push_back({"cube_3", "cube", {0.1, 0.2, 0.3}, {0, 0, 0, 1}, -1});
  const std::string line = format_frame_line(frame);
  EXPECT_NE(line.find("NaN"), std::string::npos) << line;
  EXPECT_NE(line.find("-Infinity"), std::string::npos) << line;
  const auto back = parse(line);
  ASSERT_TRUE(back) << line;
  ASSERT_EQ(back->objects.size(), 1u);
  EXPECT_EQ(back->objects[0].id, "cube_3");
  EXPECT_EQ(issues.size(), 2u);
}

TEST(PoseLog, MalformedAndTruncatedLinesAreSkippedWithTheirLine) {
  EXPECT_FALSE(parse(R"({"t": 1.0, "objects": [{"id": "cube_1", "type": "cube", "p": [0, 0)", 12));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].line, 12u);
  EXPECT_TRUE(issue_says("not valid JSON"));
  EXPECT_FALSE(parse("[1, 2, 3]"));
  EXPECT_TRUE(issue_says("must be a JSON object"));
  EXPECT_FALSE(parse(R"({"objects": []})"));
  EXPECT_TRUE(issue_says("\"t\""));
  EXPECT_FALSE(parse(R"({"t": 1})"));
  EXPECT_TRUE(issue_says("\"objects\""));
}

TEST(PoseLog, ABadObjectIsSkippedAndItsNeighboursKept) {
  struct Case {
    const char* object;
    const char* says;
  } cases[] = {
      {R"({"id": "x", "type": "cube", "p": [NaN, 0, 0], "q": [0, 0, 0, 1]})", "\"p\"[0] is not a finite number"},
      {R"({"id": "x", "type": "cube", "p": [0, Infinity, 0], "q": [0, 0, 0, 1]})", "\"p\"[1] is not a finite number"},
      {R"({"id": "x", "type": "cube", "p": [0, 0, -Infinity], "q": [0, 0, 0, 1]})", "\"p\"[2]"},
      {R"({"id": "x", "type": "cube", "p": [0, 0, 1e999], "q": [0, 0, 0, 1]})", "\"p\"[2]"},
      {R"({"id": "x", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 0]})", "zero quaternion"},
      {R"({"id": "x", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 2]})", "not of unit norm"},
      {R"({"id": "x", "type": "cube", "p": [0, 0, 0]})", "missing \"q\""},
      {R"({"id": "x", "type": "cube", "q": [0, 0, 0, 1]})", "missing \"p\""},
      {R"({"type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 1]})", "missing or empty \"id\""},
      {R"({"id": "x", "p": [0, 0, 0], "q": [0, 0, 0, 1]})", "\"type\""},
      {R"({"id": "x", "type": "cube", "p": [0, 0], "q": [0, 0, 0, 1]})", "array of 3 numbers"},
      {R"({"id": "x", "type": "cube", "p": [0, 0, "1"], "q": [0, 0, 0, 1]})", "not a finite number"},
      {R"({"id": "x", "type": "gripper", "p": [0, 0, 0], "q": [0, 0, 0, 1], "closed": 1})", "true or false"},
      {R"("just a string")", "must be a JSON object"},
  };
  for (const Case& c : cases) {
    const std::string line = std::string(R"({"t": 2.0, "objects": [{"id": "before", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 1]}, )") +
                             c.object + R"(, {"id": "after", "type": "cube", "p": [1, 0, 0], "q": [0, 0, 0, 1]}]})";
    const auto f = parse(line, 3);
    ASSERT_TRUE(f) << c.object << (issues.empty() ? "" : issues[0].message);
    ASSERT_EQ(f->objects.size(), 2u) << c.object;
    EXPECT_EQ(f->objects[0].id, "before");
    EXPECT_EQ(f->objects[1].id, "after");
    ASSERT_EQ(issues.size(), 1u) << c.object;
    EXPECT_EQ(issues[0].line, 3u);
    EXPECT_TRUE(issue_says(c.says)) << c.object << " -> " << issues[0].message;
  }
}

TEST(PoseLog, NaNInsideAStringIsData) {
  const auto f = parse(R"({"t": 0, "objects": [{"id": "NaN", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 1]}]})");
  ASSERT_TRUE(f);
  ASSERT_EQ(f->objects.size(), 1u);
  EXPECT_EQ(f->objects[0].id, "NaN");
}

TEST(PoseLog, ADuplicateIdInAFrameKeepsTheFirst) {
  const auto f = parse(R"({"t": 0, "objects": [{"id": "c", "type": "cube", "p": [1, 0, 0], "q": [0, 0, 0, 1]}, {"id": "c", "type": "cube", "p": [2, 0, 0], "q": [0, 0, 0, 1]}]})");
  ASSERT_TRUE(f);
  ASSERT_EQ(f->objects.size(), 1u);
  EXPECT_DOUBLE_EQ(f->objects[0].p[0], 1);
  EXPECT_TRUE(issue_says("twice"));
}

TEST(PoseLog, NearlyUnitQuaternionsAreRenormalised) {
  const auto f = parse(R"({"t": 0, "objects": [{"id": "c", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0.7071, 0.7071]}]})");
  ASSERT_TRUE(f);
  ASSERT_EQ(f->objects.size(), 1u);
  const auto& q = f->objects[0].q;
  EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-12);
}

TEST(PoseLog, AFileWithBadLinesKeepsItsGoodFrames) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sg_test_pose_log.jsonl";
  {
    std::ofstream out(file);
    out << R"({"t": 0.0, "objects": [{"id": "c", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 1]}]})" << "\n";
    out << "\n";
    out << "garbage\n";
    out << R"({"t": 1.0, "objects": []})" << "\n";
    out << R"({"t": 0.5, "objects": []})" << "\n";  // back in time
    out << R"({"t": 2.0, "objects": [{"id": "c", "type": "cube", "p": [0, 0)";  // truncated, no newline
  }
  std::vector<LogIssue> found;
  const auto frames = read_pose_log(file, found);
  ASSERT_TRUE(frames);
  ASSERT_EQ(frames->size(), 2u);
  EXPECT_EQ((*frames)[1].line, 4u);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].line, 3u);
  EXPECT_EQ(found[1].line, 5u);
  EXPECT_NE(found[1].message.find("t = 0.5 goes back in time (previous frame t = 1.0)"), std::string::npos)
      << found[1].message;
  EXPECT_EQ(found[2].line, 6u);
  std::filesystem::remove(file);
  EXPECT_FALSE(read_pose_log(file, found)) << "an unreadable file is an error, not an empty log";
}

TEST(PoseLog, RemovalsAreReadAndWrittenBack) {
  const auto f = parse(
      R"({"t": 2, "objects": [{"id": "cube_1", "type": "cube", "p": [0, 0, 0.025], "q": [0, 0, 0, 1]}], "removed": ["cube_2", "cone_1"]})");
  ASSERT_TRUE(f);
  EXPECT_TRUE(issues.empty());
  EXPECT_EQ(f->removed, (std::vector<std::string>{"cube_2", "cone_1"}));
  const std::string line = format_frame_line(*f);
  EXPECT_NE(line.find(R"("removed": ["cube_2", "cone_1"])"), std::string::npos) << line;
  const auto back = parse(line);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->removed, f->removed);
  EXPECT_EQ(back->objects.size(), 1u);
  // No removals: no field written.
  EXPECT_EQ(format_frame_line(LogFrame{0, {}, 0}).find("removed"), std::string::npos);
  // A frame of removals alone is a frame.
  const auto only = parse(R"({"t": 3, "objects": [], "removed": ["cube_1"]})");
  ASSERT_TRUE(only);
  EXPECT_EQ(only->removed.size(), 1u);
}

TEST(PoseLog, BadRemovalsAreSkippedWithTheirLineAndThePosesKept) {
  const std::string pose = R"({"id": "c", "type": "cube", "p": [0, 0, 0], "q": [0, 0, 0, 1]})";
  auto f = parse(R"({"t": 1, "objects": [)" + pose + R"(], "removed": "c"})", 12);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->objects.size(), 1u);
  EXPECT_TRUE(f->removed.empty());
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].line, 12u);
  EXPECT_TRUE(issue_says("\"removed\" must be an array of ids")) << issues[0].message;

  f = parse(R"({"t": 1, "objects": [], "removed": ["a", 7, "", null, "a", "b"]})");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->removed, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(issues.size(), 4u);
  EXPECT_TRUE(issue_says("\"removed\"[1] is not an id"));
  EXPECT_TRUE(issue_says("\"removed\"[2] is not an id"));
  EXPECT_TRUE(issue_says("\"removed\"[3] is not an id"));
  EXPECT_TRUE(issue_says("\"removed\"[4] ('a') appears twice"));
}

LogObject pose_of(const std::string& id, const std::string& type, double x, std::int8_t closed = -1) {
  return {id, type, {x, 0, 0.025}, {0, 0, 0, 1}, closed};
}

std::vector<std::string> ids(const PoseFrame& f) {
  std::vector<std::string> out;
  for (const PoseSample& s : f.samples) out.emplace_back(s.id);
  return out;
}
std::vector<std::string> gone(const PoseFrame& f) { return {f.removed.begin(), f.removed.end()}; }

TEST(CycleInput, TheNewestPoseWinsAndAGripperFlagLeftOutIsKept) {
  CycleInput in;
  in.add(LogFrame{0, {pose_of("g", "gripper", 0.1, 1), pose_of("c", "cube", 0.1)}, 0});
  in.add(LogFrame{1, {pose_of("g", "gripper", 0.2), pose_of("c", "cube", 0.3)}, 0});
  const PoseFrame f = in.frame(5);
  EXPECT_EQ(f.t_ns, 5);
  ASSERT_EQ(ids(f), (std::vector<std::string>{"g", "c"}));
  EXPECT_DOUBLE_EQ(f.samples[0].position[0], 0.2);
  EXPECT_EQ(f.samples[0].closed, 1) << "a later pose without the flag keeps the earlier one's";
  EXPECT_DOUBLE_EQ(f.samples[1].position[0], 0.3);
  in.add(LogFrame{2, {pose_of("g", "gripper", 0.2, 0)}, 0});
  EXPECT_EQ(in.frame(5).samples[0].closed, 0) << "a later flag wins";
  in.clear();
  EXPECT_TRUE(in.frame(6).samples.empty());
}

TEST(CycleInput, ARemovalDropsTheEarlierPoseAndALaterPoseComesBack) {
  CycleInput in;
  in.add(LogFrame{0, {pose_of("a", "cube", 0.1), pose_of("b", "cube", 0.2, 1)}, 0});
  in.add(LogFrame{1, {}, 0, {"a"}});
  EXPECT_FALSE(in.has_pose("a"));
  EXPECT_TRUE(in.removed_now("a"));
  PoseFrame f = in.frame(2);
  EXPECT_EQ(ids(f), (std::vector<std::string>{"b"}));
  EXPECT_EQ(gone(f), (std::vector<std::string>{"a"}));
  // Back in a later frame of the cycle, as another type: removal and pose
  // both go to the engine, which takes the removal first.
  in.add(LogFrame{2, {pose_of("a", "cone", 0.5)}, 0});
  EXPECT_TRUE(in.has_pose("a"));
  EXPECT_FALSE(in.removed_now("a"));
  f = in.frame(3);
  EXPECT_EQ(ids(f), (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(f.samples[1].type, "cone");
  EXPECT_EQ(gone(f), (std::vector<std::string>{"a"}));
  // Removed and posed in one frame: leaves and comes back; listed once.
  in.add(LogFrame{3, {pose_of("b", "cube", 0.9)}, 0, {"b", "a"}});
  f = in.frame(4);
  EXPECT_EQ(ids(f), (std::vector<std::string>{"b"}));
  EXPECT_DOUBLE_EQ(f.samples[0].position[0], 0.9);
  EXPECT_EQ(f.samples[0].closed, -1) << "a flag from before the removal does not carry over";
  EXPECT_EQ(gone(f), (std::vector<std::string>{"a", "b"}));
}

}  // namespace
}  // namespace sg::io
