// The DDS tools as a user runs them, in separate processes over Cyclone DDS
// on the loopback config: sg-sim --publish, sg record, sg replay, sg dot.
// Every test uses cells of its own (name + pid), so tests running in
// parallel, or another run on the same machine, never mix.

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "sg/dds/dds_edge.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/pose_log.hpp"
#include "process.hpp"
#include "sg/io/time_text.hpp"

namespace sg::test {
namespace {

using namespace std::chrono_literals;
using io::LogFrame;
using io::LogObject;
using io::NamedTriplet;

const std::string kConfigDir = SG_SOURCE_CONFIG_DIR;
const std::string kLoopback = kConfigDir + "/dds/loopback.xml";
const std::string kLateArrival = kConfigDir + "/scenarios/late_arrival.toml";
const std::string kStacking = kConfigDir + "/scenarios/thesis_test1_stacking.toml";

std::string unique_cell(const std::string& name) { return name + "_" + std::to_string(getpid()); }

std::string dds_flags(const std::string& cell) {
  return " --cell " + cell + " --dds-config " + shell_quoted(kLoopback);
}

std::string sg(const std::string& args) { return bin("sg") + " " + args; }
std::string sim(const std::string& args) { return bin("sg-sim") + " " + args; }

std::vector<LogFrame> read_log(const std::filesystem::path& file) {
  std::vector<io::LogIssue> issues;
  Expected<std::vector<LogFrame>> frames = io::read_pose_log(file, issues);
  EXPECT_TRUE(frames.has_value()) << (frames ? "" : frames.error().message);
  for (const io::LogIssue& issue : issues) ADD_FAILURE() << file << ":" << issue.line << ": " << issue.message;
  return frames ? std::move(frames.value()) : std::vector<LogFrame>{};
}

// The same frames, in the same order, at the same times to the nanosecond,
// with the same objects and poses to 1e-6. Reports the first difference only.
::testing::AssertionResult same_frames(const std::vector<LogFrame>& actual, const std::vector<LogFrame>& expected) {
  const std::size_t n = std::min(actual.size(), expected.size());
  for (std::size_t i = 0; i < n; ++i) {
    const LogFrame& a = actual[i];
    const LogFrame& e = expected[i];
    auto differ = [&](const std::string& what) {
      return ::testing::AssertionFailure()
             << "frame " << i << " (t=" << io::exact_seconds_text(e.t_ns) << "): " << what
             << "\n  got:      " << io::format_frame_line(a)
             << "\n  expected: " << io::format_frame_line(e);
    };
    if (a.t_ns != e.t_ns) return differ("t differs");
    if (a.objects.size() != e.objects.size()) return differ("object count differs");
    for (std::size_t k = 0; k < e.objects.size(); ++k) {
      const LogObject& ao = a.objects[k];
      const LogObject& eo = e.objects[k];
      if (ao.id != eo.id || ao.type != eo.type || ao.closed != eo.closed) return differ("object " + eo.id + " differs");
      for (int j = 0; j < 3; ++j) {
        if (std::abs(ao.p[j] - eo.p[j]) > 1e-6) return differ("position of " + eo.id + " differs");
      }
      for (int j = 0; j < 4; ++j) {
        if (std::abs(ao.q[j] - eo.q[j]) > 1e-6) return differ("orientation of " + eo.id + " differs");
      }
    }
  }
  if (actual.size() != expected.size()) {
    return ::testing::AssertionFailure() << actual.size() << " frames, expected " << expected.size()
                                         << " (the others agree)";
  }
  return ::testing::AssertionSuccess();
}

std::vector<LogFrame> simulate(const std::string& scenario, const std::filesystem::path& out) {
  const ProcessResult r = run(sim("--scenario " + shell_quoted(scenario) + " --out " + shell_quoted(out)));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read_log(out);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A recorder whose reader exists, so that a publisher started next finds it
// in its first round of discovery. (A publisher starts once it matched some
// reader of the topic — here maybe another test's recorder — and a reader
// that joins later misses what was sent before: DDS volatile data.)
std::unique_ptr<Background> start_recorder(const std::filesystem::path& log, const std::string& extra,
                                           const std::string& cell) {
  auto recorder = std::make_unique<Background>(sg("record --out " + shell_quoted(log) + extra + dds_flags(cell)));
  EXPECT_TRUE(eventually([&] { return contains(recorder->err(), "sg record: recording cell"); }, 10s))
      << recorder->err();
  return recorder;
}

TEST(DdsTools, RecordThenReplayGivesTheSameLog) {
  TempDir dir;
  const std::string cell = unique_cell("round_trip");
  const std::vector<LogFrame> expected = simulate(kLateArrival, dir / "expected.jsonl");
  ASSERT_GT(expected.size(), 1000u);

  // The simulator publishes at 20x while a recorder records.
  const auto recorder = start_recorder(dir / "first.jsonl", " --timeout 3", cell);
  const ProcessResult published = run_with_timeout(
      sim("--scenario " + shell_quoted(kLateArrival) + " --publish --speed 20" + dds_flags(cell)), 60s);
  ASSERT_EQ(published.exit_code, 0) << published.err;
  EXPECT_TRUE(contains(published.err, "published 1751 of 1751 frames")) << published.err;
  ASSERT_EQ(recorder->wait_exit(20s), 0) << recorder->err();
  EXPECT_TRUE(contains(recorder->err(), "1751 frames, 3 objects")) << recorder->err();
  const std::vector<LogFrame> first = read_log(dir / "first.jsonl");
  EXPECT_TRUE(same_frames(first, expected));

  // The recording replayed while a second recorder records; this one is
  // stopped by a signal, and must still have written every frame.
  const auto second = start_recorder(dir / "second.jsonl", "", cell);
  const ProcessResult replayed =
      run_with_timeout(sg("replay " + shell_quoted(dir / "first.jsonl") + " --speed 20" + dds_flags(cell)), 60s);
  ASSERT_EQ(replayed.exit_code, 0) << replayed.err;
  EXPECT_TRUE(contains(replayed.err, "1751 of 1751 frames")) << replayed.err;
  second->signal(SIGINT);
  ASSERT_EQ(second->wait_exit(5s), 0) << second->err();
  EXPECT_TRUE(contains(second->err(), "stopped by signal")) << second->err();
  EXPECT_TRUE(same_frames(read_log(dir / "second.jsonl"), expected));
}

TEST(DdsTools, TwoCellsInOneDomainNeverMix) {
  TempDir dir;
  const std::string cell_a = unique_cell("mix_a");
  const std::string cell_b = unique_cell("mix_b");
  const std::vector<LogFrame> expected_a = simulate(kLateArrival, dir / "expected_a.jsonl");
  const std::vector<LogFrame> expected_b = simulate(kStacking, dir / "expected_b.jsonl");

  const auto record_a = start_recorder(dir / "a.jsonl", " --timeout 3", cell_a);
  const auto record_b = start_recorder(dir / "b.jsonl", " --timeout 3", cell_b);
  // Both sources at once, on one topic.
  Background publish_a(sim("--scenario " + shell_quoted(kLateArrival) + " --publish --speed 20" + dds_flags(cell_a)));
  Background publish_b(sim("--scenario " + shell_quoted(kStacking) + " --publish --speed 20" + dds_flags(cell_b)));
  ASSERT_EQ(publish_a.wait_exit(60s), 0) << publish_a.err();
  ASSERT_EQ(publish_b.wait_exit(60s), 0) << publish_b.err();
  ASSERT_EQ(record_a->wait_exit(20s), 0) << record_a->err();
  ASSERT_EQ(record_b->wait_exit(20s), 0) << record_b->err();

  const std::vector<LogFrame> a = read_log(dir / "a.jsonl");
  const std::vector<LogFrame> b = read_log(dir / "b.jsonl");
  // The stacking scene has a cone; the late-arrival scene has none.
  EXPECT_FALSE(contains(slurp(dir / "a.jsonl"), "cone_1"));
  EXPECT_TRUE(contains(slurp(dir / "b.jsonl"), "cone_1"));
  EXPECT_TRUE(same_frames(a, expected_a));
  EXPECT_TRUE(same_frames(b, expected_b));
}

// A log recorded from a real cell: Unix epoch times, which a double holds
// only to 2.4e-7 s. Replayed into sgd with a recorder beside it, every stamp
// arrives exactly; a time the stamp cannot hold is reported with its line.
TEST(DdsTools, ReplayKeepsThePaceAndEpochStampsAndSkipsBadLines) {
  TempDir dir;
  const std::string cell = unique_cell("replay_pace");
  const LogObject cube{"cube_1", "cube", {0.1, 0.2, 0.025}, {0, 0, 0, 1}, -1};
  const std::int64_t t0_ns = 1'700'000'000'123'456'789;
  std::vector<LogFrame> frames;
  for (int k = 0; k < 3; ++k) {
    LogFrame f{t0_ns + k * std::int64_t{500'000'000}, {cube}, 0};
    f.objects[0].p[0] += 0.01 * k;
    frames.push_back(f);
  }
  frames[1].t_ns += 100;  // between two doubles of that size
  frames[2].removed = {"cube_7"};  // the pose topic carries removals: recorded as they were
  {
    std::ofstream log(dir / "log.jsonl");
    log << io::format_frame_line(frames[0]) << "\n{\"t\": 1700000000.2, \"objects\": [truncated\n"
        << io::format_frame_line(frames[1]) << "\n"
        << io::format_frame_line(frames[2]) << "\n"
        << "{\"t\": 2200000000, \"objects\": []}\n";  // after 2038: no stamp holds it
  }
  Background sgd(bin("sgd") + dds_flags(cell));
  ASSERT_TRUE(eventually([&] { return contains(sgd.err(), "listening on"); }, 15s)) << sgd.err();
  const auto recorder = start_recorder(dir / "rec.jsonl", " --timeout 3", cell);
  const auto start = std::chrono::steady_clock::now();
  const ProcessResult replayed =
      run_with_timeout(sg("replay " + shell_quoted(dir / "log.jsonl") + " --speed 2" + dds_flags(cell)), 60s);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(replayed.exit_code, 0) << replayed.err;
  EXPECT_TRUE(contains(replayed.err, "log.jsonl:2: ")) << replayed.err;
  EXPECT_TRUE(contains(replayed.err, "log.jsonl:5: t = 2200000000.0 s does not fit the pose message's stamp"))
      << replayed.err;
  EXPECT_TRUE(contains(replayed.err, "3 of 3 frames")) << replayed.err;
  EXPECT_TRUE(contains(replayed.err, "(t 1700000000.123 to 1700000001.123)")) << replayed.err;
  // 1 s of log at twice the speed: the last frame goes out 0.5 s after the first.
  EXPECT_GE(elapsed, 0.5);
  ASSERT_EQ(recorder->wait_exit(20s), 0) << recorder->err();
  EXPECT_TRUE(same_frames(read_log(dir / "rec.jsonl"), frames));
  const std::string recorded = slurp(dir / "rec.jsonl");
  EXPECT_TRUE(contains(recorded, "{\"t\": 1700000000.123456789, ")) << recorded;
  EXPECT_TRUE(contains(recorded, "{\"t\": 1700000000.623456889, ")) << recorded;
  EXPECT_TRUE(contains(recorded, "\"removed\": [\"cube_7\"]")) << "the removal went over DDS:\n" << recorded;
  EXPECT_TRUE(contains(recorder->err(), "t 1700000000.123 to 1700000001.123 (1.000 s)")) << recorder->err();
  // sgd took all three, every object.
  sgd.signal(SIGTERM);
  ASSERT_EQ(sgd.wait_exit(5s), 0) << sgd.err();
  EXPECT_TRUE(contains(sgd.err(), " 3 frames, ")) << sgd.err();
  EXPECT_TRUE(contains(sgd.err(), " 0 input errors")) << sgd.err();
}

// A SceneGraph_ sample as sgd writes it (run 1; event number = cycle).
void write_graph(dds_entity_t writer, std::uint64_t cycle, const std::vector<NamedTriplet>& triplets) {
  dds::SceneGraphMessage msg;
  const dds::GraphSnapshot s{1, cycle, cycle, static_cast<std::int64_t>(cycle) * 10'000'000, triplets};
  ASSERT_EQ(dds_write(writer, &msg.fill(s)), DDS_RETCODE_OK);
}

// The line of a node in sg dot's DOT output.
std::string node_line(const std::string& dot, const std::string& id) {
  const std::string start = "\"" + id + "\" [label=<";
  const auto at = dot.find(start);
  if (at == std::string::npos) return "";
  return dot.substr(at, dot.find('\n', at) - at);
}

// Well-formed XML, checked by hand (no XML library among the project's
// dependencies): tags nest and close, attributes are quoted, comments,
// declarations and entities are closed.
::testing::AssertionResult well_formed_xml(const std::string& x) {
  std::vector<std::string> open;
  std::size_t i = 0;
  bool root_seen = false;
  auto fail = [&](const std::string& why) {
    return ::testing::AssertionFailure() << why << " at offset " << i << ": ..." << x.substr(i, 60);
  };
  while (i < x.size()) {
    if (x[i] != '<') {
      if (x[i] == '&') {
        const auto semi = x.find(';', i);
        if (semi == std::string::npos || semi - i > 10) return fail("unterminated entity");
      } else if (open.empty() && !std::isspace(static_cast<unsigned char>(x[i]))) {
        return fail("text outside the root element");
      }
      ++i;
      continue;
    }
    auto skip_to = [&](const std::string& end) {
      const auto e = x.find(end, i);
      if (e == std::string::npos) return false;
      i = e + end.size();
      return true;
    };
    if (x.compare(i, 4, "<!--") == 0) {
      if (!skip_to("-->")) return fail("unterminated comment");
    } else if (x.compare(i, 9, "<![CDATA[") == 0) {
      if (!skip_to("]]>")) return fail("unterminated CDATA");
    } else if (x.compare(i, 2, "<?") == 0) {
      if (!skip_to("?>")) return fail("unterminated processing instruction");
    } else if (x.compare(i, 2, "<!") == 0) {
      int depth = 0;
      for (; i < x.size(); ++i) {
        if (x[i] == '<') ++depth;
        if (x[i] == '>' && --depth == 0) break;
      }
      if (i++ >= x.size()) return fail("unterminated declaration");
    } else {
      const bool closing = x.compare(i, 2, "</") == 0;
      std::size_t j = i + (closing ? 2 : 1);
      const std::size_t name_start = j;
      while (j < x.size() && !std::isspace(static_cast<unsigned char>(x[j])) && x[j] != '>' && x[j] != '/') ++j;
      const std::string name = x.substr(name_start, j - name_start);
      if (name.empty()) return fail("a tag without a name");
      char quote = 0;
      for (; j < x.size(); ++j) {
        if (quote != 0) {
          if (x[j] == quote) quote = 0;
        } else if (x[j] == '"' || x[j] == '\'') {
          quote = x[j];
        } else if (x[j] == '<') {
          return fail("'<' inside a tag");
        } else if (x[j] == '>') {
          break;
        }
      }
      if (j >= x.size()) return fail("unterminated tag <" + name);
      const bool empty = x[j - 1] == '/';
      if (closing) {
        if (open.empty() || open.back() != name) return fail("</" + name + "> closes nothing open");
        open.pop_back();
      } else if (!empty) {
        if (open.empty() && root_seen) return fail("a second root element");
        open.push_back(name);
      }
      root_seen = true;
      i = j + 1;
    }
  }
  if (!open.empty()) return ::testing::AssertionFailure() << "<" << open.back() << "> is never closed";
  if (!root_seen) return ::testing::AssertionFailure() << "no element";
  return ::testing::AssertionSuccess();
}

TEST(DdsTools, DotRendersTheCurrentGraphAndEveryChange) {
  TempDir dir;
  const std::string cell = unique_cell("dot");
  Expected<dds::Participant> participant = dds::Participant::create(kLoopback, cell);
  ASSERT_TRUE(participant) << participant.error().message;
  Expected<dds_entity_t> writer = participant->writer(dds::Topic::kSceneGraph);
  ASSERT_TRUE(writer) << writer.error().message;
  Expected<dds::Participant> other = dds::Participant::create(kLoopback, unique_cell("dot_other"));
  ASSERT_TRUE(other) << other.error().message;
  Expected<dds_entity_t> other_writer = other->writer(dds::Topic::kSceneGraph);
  ASSERT_TRUE(other_writer) << other_writer.error().message;

  // Written before any sg dot starts: each one below is a late joiner.
  write_graph(*other_writer, 7, {{"intruder", "upright", "intruder"}});
  const std::vector<NamedTriplet> graph = {{"gripper_1", "closed", "gripper_1"}, {"gripper_1", "holding", "cube_1"},
                                           {"cube_1", "upright", "cube_1"},      {"cube_1", "held", "cube_1"},
                                           {"cube_1", "stacked", "cube_1"},      {"cube_1", "on_top_of", "cube_2"},
                                           {"cube_2", "upright", "cube_2"},      {"cube_2", "blocked", "cube_2"}};
  write_graph(*writer, 1, graph);

  const ProcessResult dot =
      run_with_timeout(sg("dot --once --timeout 10 --out " + shell_quoted(dir / "graph.dot") + dds_flags(cell)), 30s);
  ASSERT_EQ(dot.exit_code, 0) << dot.err;
  const std::string text = slurp(dir / "graph.dot");
  EXPECT_TRUE(contains(text, "digraph")) << text;
  // One node per object, its id and then its attributes inside it.
  const std::string gripper = node_line(text, "gripper_1");
  const std::string cube_1 = node_line(text, "cube_1");
  const std::string cube_2 = node_line(text, "cube_2");
  EXPECT_TRUE(contains(gripper, "<B>gripper_1</B>") && contains(gripper, "closed")) << text;
  EXPECT_TRUE(contains(cube_1, "<B>cube_1</B>")) << text;
  for (const char* attr : {"upright", "held", "stacked"}) EXPECT_TRUE(contains(cube_1, attr)) << attr << "\n" << text;
  EXPECT_LT(cube_1.find("cube_1"), cube_1.find("upright")) << "the id comes first";
  EXPECT_TRUE(contains(cube_2, "upright") && contains(cube_2, "blocked")) << text;
  EXPECT_FALSE(contains(cube_2, "held")) << text;
  // Relations as labelled arrows, subject -> object; attributes are no arrows.
  EXPECT_TRUE(contains(text, "\"gripper_1\" -> \"cube_1\" [label=\"holding\"]")) << text;
  EXPECT_TRUE(contains(text, "\"cube_1\" -> \"cube_2\" [label=\"on_top_of\"]")) << text;
  EXPECT_FALSE(contains(text, "\"cube_1\" -> \"cube_1\"")) << text;
  EXPECT_FALSE(contains(text, "intruder")) << "another cell's graph was drawn:\n" << text;

  const ProcessResult svg =
      run_with_timeout(sg("dot --once --timeout 10 --out " + shell_quoted(dir / "graph.svg") + dds_flags(cell)), 30s);
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  const std::string svg_text = slurp(dir / "graph.svg");
  EXPECT_TRUE(contains(svg_text, "<svg")) << svg_text;
  EXPECT_TRUE(well_formed_xml(svg_text));
  for (const char* word : {"gripper_1", "cube_1", "cube_2", "on_top_of", "holding", "blocked"}) {
    EXPECT_TRUE(contains(svg_text, word)) << word;
  }

  const ProcessResult png =
      run_with_timeout(sg("dot --once --timeout 10 --out " + shell_quoted(dir / "graph.png") + dds_flags(cell)), 30s);
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_EQ(slurp(dir / "graph.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));

  // Running: the current graph at once, then again on a change; it ends
  // after --timeout seconds without one.
  Background live(sg("dot --timeout 3 --out " + shell_quoted(dir / "live.dot") + dds_flags(cell)));
  const auto has = [&](const std::string& part) {
    for (int k = 0; k < 200 && !contains(slurp(dir / "live.dot"), part); ++k) std::this_thread::sleep_for(50ms);
    return contains(slurp(dir / "live.dot"), part);
  };
  ASSERT_TRUE(has("\"cube_1\" -> \"cube_2\"")) << live.err();
  std::vector<NamedTriplet> next = graph;
  next.push_back({"cube_3", "on_top_of", "cube_1"});
  write_graph(*writer, 2, next);
  EXPECT_TRUE(has("\"cube_3\" -> \"cube_1\" [label=\"on_top_of\"]")) << live.err();
  // A peer that writes names no sgd would pass (invalid UTF-8, control
  // characters, quotes and markup): the picture is drawn, the names shown
  // escaped; sg echo's JSON stays valid JSON.
  next.push_back({"bad\xff\xfe\x01\"<b>", "on_top_of", "cube_2"});
  write_graph(*writer, 3, next);
  EXPECT_TRUE(has("bad\\xFF\\xFE\\x01")) << slurp(dir / "live.dot") << live.err();
  const ProcessResult echo = run_with_timeout(sg("echo --format json --timeout 1" + dds_flags(cell)), 30s);
  ASSERT_EQ(echo.exit_code, 0) << echo.err;
  ASSERT_FALSE(echo.out.empty()) << echo.err;
  const nlohmann::json record = nlohmann::json::parse(echo.out.substr(0, echo.out.find('\n')));
  EXPECT_EQ(record["triplets"].size(), next.size()) << echo.out;
  const ProcessResult echo_text = run_with_timeout(sg("echo --timeout 1" + dds_flags(cell)), 30s);
  EXPECT_TRUE(contains(echo_text.out, "(bad\\xFF\\xFE\\x01\"<b>, on_top_of, cube_2)")) << echo_text.out;
  ASSERT_EQ(live.wait_exit(20s), 0) << live.err();
  EXPECT_TRUE(contains(live.err(), "3 pictures")) << live.err();

  // Nothing half-written is left beside the pictures.
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << "left behind: " << entry.path();
  }
}

TEST(DdsTools, NothingToRecordOrRenderWithinTheTimeout) {
  TempDir dir;
  const std::string cell = unique_cell("nobody");
  const ProcessResult record =
      run_with_timeout(sg("record --timeout 0.5 --out " + shell_quoted(dir / "empty.jsonl") + dds_flags(cell)), 30s);
  EXPECT_EQ(record.exit_code, 0) << record.err;
  EXPECT_TRUE(contains(record.err, "0 frames")) << record.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "empty.jsonl"));
  EXPECT_EQ(slurp(dir / "empty.jsonl"), "");

  const ProcessResult dot =
      run_with_timeout(sg("dot --once --timeout 0.5 --out " + shell_quoted(dir / "none.svg") + dds_flags(cell)), 30s);
  EXPECT_EQ(dot.exit_code, 1) << dot.err;
  EXPECT_TRUE(contains(dot.err, "no scene graph of cell " + cell)) << dot.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "none.svg"));

  // sg echo too ends at --timeout with nothing to follow (no sgd, or a
  // mistyped --cell), and --at prints no graph it did not get.
  const auto start = std::chrono::steady_clock::now();
  const ProcessResult echo = run_with_timeout(sg("echo --at 1,2 --timeout 0.5" + dds_flags(cell)), 30s);
  EXPECT_EQ(echo.exit_code, 1) << echo.err;
  EXPECT_EQ(echo.out, "") << "a graph that never came was printed";
  EXPECT_TRUE(contains(echo.err, "no scene graph of cell " + cell + " came within 0.5 s")) << echo.err;
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
}

// sg status: what sgd says of its cell, as an operator (or a test on
// another host) reads it.
TEST(DdsTools, StatusPrintsWhatSgdReportsOfItsCell) {
  const std::string cell = unique_cell("status");
  Background sgd(bin("sgd") + dds_flags(cell));
  const ProcessResult json = run_with_timeout(sg("status --once --format json --timeout 20" + dds_flags(cell)), 30s);
  ASSERT_EQ(json.exit_code, 0) << json.err << "\nsgd: " << sgd.err();
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["cell"], cell);
  EXPECT_EQ(j["pool_capacity"], 1024);  // config/thesis_cell.toml's [capacity]
  EXPECT_EQ(j["objects"], 0);
  EXPECT_TRUE(j["stale_objects"].is_array() && j["stale_objects"].empty()) << json.out;
  EXPECT_FALSE(j["realtime"].get<std::string>().empty()) << json.out;
  EXPECT_GT(j["period_us"].get<double>(), 0.0);

  const ProcessResult text = run_with_timeout(sg("status --once --timeout 20" + dds_flags(cell)), 30s);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_TRUE(contains(text.out, "cell=" + cell + " ")) << text.out;
  EXPECT_TRUE(contains(text.out, " stale=- ")) << text.out;
  EXPECT_EQ(std::count(text.out.begin(), text.out.end(), '\n'), 1) << "--once: one line\n" << text.out;
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(3s), 0) << sgd.err();

  // No sgd for this cell: says so and fails.
  const ProcessResult none = run_with_timeout(sg("status --timeout 0.5" + dds_flags(unique_cell("nobody"))), 30s);
  EXPECT_EQ(none.exit_code, 1) << none.err;
  EXPECT_TRUE(contains(none.err, "no status of cell")) << none.err;
}

TEST(DdsTools, BadArgumentsExitTwoNamingTheProblem) {
  TempDir dir;
  {
    std::ofstream(dir / "log.jsonl") << "{\"t\": 0, \"objects\": []}\n";
    std::ofstream(dir / "bad.xml") << "<CycloneDDS><Domain><General><NoSuchSetting>1</NoSuchSetting></General>"
                                      "</Domain></CycloneDDS>\n";
  }
  const std::string log = shell_quoted(dir / "log.jsonl");
  const std::string scenario = " --scenario " + shell_quoted(kLateArrival);
  const std::string loopback = " --dds-config " + shell_quoted(kLoopback);
  const std::string long_cell(64, 'c');
  // Where a tool would write if it went wrong and did not stop.
  const std::string x = shell_quoted(dir / "x.jsonl");
  const std::string graph = shell_quoted(dir / "graph.svg");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {sg("record"), "--out is required"},
      {sg("record --ot " + x), "did you mean '--out'"},
      {sg("record --out ''"), "--out needs a file name"},
      {sg("record --out " + x + " --timeout 0"), "--timeout"},
      {sg("record --out " + x + " --timeout soon"), "--timeout"},
      {sg("record --out " + x + " --tiemout 3"), "did you mean '--timeout'"},
      {sg("record --out " + x + " --cell ''"), "--cell"},
      {sg("record --out " + x + " --cell " + long_cell), "at most 63"},
      {sg("record --out " + x + " --dds-config /no/such.xml"), "/no/such.xml: no such file"},
      {sg("record --out /no/such/dir/x.jsonl" + loopback), "cannot open /no/such/dir/x.jsonl"},
      {sg("record --out " + x + " --timeout"), "--timeout needs a value"},
      {sg("replay"), "LOG is required"},
      {sg("replay " + shell_quoted(dir / "missing.jsonl") + loopback), "missing.jsonl"},
      {sg("replay " + log + " --speed 0"), "--speed"},
      {sg("replay " + log + " --speed fast"), "--speed"},
      {sg("replay " + log + " " + log), "unexpected argument '" + (dir / "log.jsonl").string() + "'"},
      {sg("replay " + log + " --sped 2"), "did you mean '--speed'"},
      {sg("replay " + log + " --dds-config " + shell_quoted(dir / "bad.xml")), "bad.xml"},
      {sg("replay " + log + " --source " + std::string(64, 's')), "--source: '"},
      {sg("replay " + log + " --source $(printf 'cam\\001')"), "not printable UTF-8"},
      {sg("record --out " + x + " --cell 2nd_cell"), "starts with a digit"},
      {sg("record --out " + x + " --cell cell-a"), "holds '-'"},
      {sg("dot"), "--out is required"},
      {sg("dot --ou " + graph), "did you mean '--out'"},
      {sg("dot --out " + shell_quoted(dir / "graph.pdf") + ""), "must end in .svg, .png or .dot"},
      {sg("dot --out /no/such/dir/graph.svg"), "no directory /no/such/dir"},
      {sg("dot --out " + graph + " --timeout -1"), "--timeout"},
      {sg("dot --out " + graph + " --onc"), "did you mean '--once'"},
      {sg("dot --out " + graph + " --dds-config /no/such.xml"), "/no/such.xml: no such file"},
      {sg("echo --format yaml"), "--format: must be text or json"},
      {sg("echo --at 1,abc"), "--at: must be a comma-separated list of finite times"},
      {sg("echo --timeout 0"), "--timeout"},
      {sg("echo --timeut 3"), "did you mean '--timeout'"},
      {sg("echo --cell " + long_cell), "at most 63"},
      {sg("echo --dds-config /no/such.xml"), "/no/such.xml: no such file"},
      {sg("echo --timeout"), "--timeout needs a value"},
      {sim(scenario + " --out " + x + " --publish"), "--out excludes --publish"},
      {sim(scenario), "--out LOG.jsonl or --publish is required"},
      {sim(scenario + " --publish --speed 0"), "--speed"},
      {sim(scenario + " --out " + x + " --speed 2"), "--speed requires --publish"},
      {sim(scenario + " --out " + x + " --cell a"), "--cell requires --publish"},
      {sim(scenario + " --out " + x + " --dds-config " + shell_quoted(kLoopback)), "--dds-config requires --publish"},
      {sim(" --out " + x), "--scenario is required"},
      {sim(" --scenari " + shell_quoted(kLateArrival) + " --out " + x), "did you mean '--scenario'"},
      {sim(scenario + " --out " + x + " --sped 2"), "did you mean '--speed'"},
      {sim(scenario + " --out"), "--out needs a value"},
      {sim(scenario + " --out " + x + " --dropout 1"), "--dropout: must be a number in [0, 1), not '1'"},
      {sim(scenario + " --out " + x + " --seed -1"), "--seed: must be a whole number"},
      {sim(scenario + " --out " + x + " --rate-hz 0"), "--rate-hz: must be a finite number > 0"},
      {sim(scenario + " --publish --cell " + long_cell), "at most 63"},
      {sim(scenario + " --publish --dds-config /no/such.xml"), "/no/such.xml: no such file"},
      {sim(scenario + " --publish --dds-config " + shell_quoted(dir / "bad.xml")), "bad.xml"},
      {sim(" --scenario /no/such.toml --publish" + loopback), "/no/such.toml"},
      {sg("status --format yaml"), "--format: must be text or json"},
      {sg("status --timeout 0"), "--timeout"},
      {sg("status --onec"), "did you mean '--once'"},
      {sg("status --cell " + long_cell), "at most 63"},
      {sg("status --dds-config /no/such.xml"), "/no/such.xml: no such file"},
  };
  for (const auto& [command, message] : cases) {
    const ProcessResult r = run_with_timeout(command, 30s);
    EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, message)) << command << "\nexpected '" << message << "' in:\n" << r.err;
  }
  for (const std::string& command :
       {sg("record --help"), sg("replay --help"), sg("dot --help"), sg("status --help"), sim("--help")}) {
    const ProcessResult r = run(command);
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_TRUE(contains(r.out, "--dds-config") && contains(r.out, "--cell")) << command << "\n" << r.out;
  }
}

// Every live subcommand answers --help with its own options (exit 0, on
// stdout) and meets a misspelt option with the nearest one (exit 2).
TEST(DdsTools, EverySubcommandHasHelpAndSuggestsTheNearestOption) {
  struct Case {
    std::string command;
    std::vector<std::string> options;
    std::string typo, suggestion;
  };
  const std::vector<Case> cases = {
      {"echo", {"--cell", "--format", "--at", "--timeout", "--dds-config"}, "--fromat json", "--format"},
      {"dot", {"--out", "--once", "--cell", "--timeout", "--dds-config"}, "--out x.svg --cel c", "--cell"},
      {"record", {"--out", "--format", "--chunk-size", "--chunk-seconds", "--cell", "--timeout", "--dds-config"}, "--out x.jsonl --dds-confg x", "--dds-config"},
      {"replay", {"LOG", "--speed", "--cell", "--dds-config"}, "log.jsonl --spede 2", "--speed"},
      {"status", {"--cell", "--format", "--once", "--timeout", "--dds-config"}, "--tmeout 1", "--timeout"},
  };
  for (const Case& c : cases) {
    const ProcessResult help = run(sg(c.command + " --help"));
    EXPECT_EQ(help.exit_code, 0) << c.command;
    EXPECT_TRUE(contains(help.out, "sg " + c.command)) << help.out;
    for (const std::string& option : c.options) EXPECT_TRUE(contains(help.out, option)) << c.command << ": " << option;
    EXPECT_EQ(run(sg(c.command + " -h")).out, help.out) << c.command;
    const ProcessResult typo = run_with_timeout(sg(c.command + " " + c.typo), 30s);
    EXPECT_EQ(typo.exit_code, 2) << c.command << " " << c.typo;
    EXPECT_TRUE(contains(typo.err, "sg " + c.command + ": unknown option")) << typo.err;
    EXPECT_TRUE(contains(typo.err, "did you mean '" + c.suggestion + "'")) << typo.err;
  }
}

// sg-latency's command line: its options in --help, bad ones exit 2 naming
// the option, before any DDS.
TEST(DdsTools, LatencyCommandLine) {
  const std::string latency = bin("sg-latency");
  const ProcessResult help = run(latency + " --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--cell", "--rounds", "--format", "--dds-config"}) {
    EXPECT_TRUE(contains(help.out, option)) << option << " not in:\n" << help.out;
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "--cell is required"},
      {"--cell c --rounds 0", "--rounds"},
      {"--cell c --rounds many", "--rounds"},
      {"--cell c --format xml", "--format: must be text or json"},
      {"--cell c --rouds 3", "did you mean '--rounds'"},
      {"--cell", "--cell needs a value"},
      {"--cell c --dds-config /no/such.xml", "/no/such.xml: no such file"},
  };
  for (const auto& [args, message] : cases) {
    const ProcessResult r = run_with_timeout(latency + " " + args, 30s);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "sg-latency: ") && contains(r.err, message)) << args << "\n" << r.err;
  }
}

}  // namespace
}  // namespace sg::test
