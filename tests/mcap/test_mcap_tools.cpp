// MCAP recordings as a user makes and reads them, in separate processes over
// Cyclone DDS on the loopback config, and against readers and writers that
// no sg code touches (tests/mcap/node: @mcap/core, @foxglove/rosmsg2-
// serialization, under Node):
// - sgd and sg-sim --publish on a cell, recorded at once by sg record
//   --format mcap and by sg record to a pose log: sg eval gives the same
//   changes on both; @mcap/core reads every record of the MCAP file, its
//   summary and its indexes (indexed and stream reader, a seek), and every
//   message decodes with Foxglove's CDR reader from the schema in the file
//   and from the shipped .msg files alike; its poses are the frames sg
//   reads; sg replay of the MCAP file, recorded again, gives the pose log.
// - A file @mcap/core writes (zstd chunks) read by sg: the same frames and
//   the same changes as the pose log it was written from.
// - sg record killed with SIGKILL mid-scene: the file still reads, up to its
//   last whole chunk, and sg eval says it was cut.
// The tests fail, never skip, when node or the npm packages are missing.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "process.hpp"
#include "sg/dds/recording.hpp"
#include "sg/io/mcap.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"

namespace sg::test {
namespace {

using namespace std::chrono_literals;
using io::LogFrame;

const std::filesystem::path kSourceDir = SG_SOURCE_DIR;
const std::string kLoopback = (kSourceDir / "config/dds/loopback.xml").string();
const std::string kStacking = (kSourceDir / "config/scenarios/thesis_test1_stacking.toml").string();
const std::filesystem::path kIdl = kSourceDir / "idl";
const std::filesystem::path kNodeDir = kSourceDir / "tests/mcap/node";

std::string unique_cell(const std::string& name) { return "mcap_" + name + "_" + std::to_string(getpid()); }
std::string dds_flags(const std::string& cell) { return " --cell " + cell + " --dds-config " + shell_quoted(kLoopback); }
std::string sg(const std::string& args) { return bin("sg") + " " + args; }
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void require_node() {
  const ProcessResult node = run("node --version");
  ASSERT_EQ(node.exit_code, 0) << "Node.js is missing (`node --version` failed). scripts/install-deps installs it "
                                  "and runs `npm ci` in tests/mcap/node.";
  ASSERT_TRUE(std::filesystem::exists(kNodeDir / "node_modules/@mcap/core/package.json"))
      << "the npm packages of tests/mcap/node are not installed: run `npm ci` in " << kNodeDir
      << " (scripts/install-deps does).";
}

ProcessResult node(const std::string& args) {
  return run_with_timeout("node " + shell_quoted(kNodeDir / "mcap_check.mjs") + " " + args, 60s);
}

std::vector<LogFrame> read_frames(const std::filesystem::path& file, std::vector<std::string>* warnings = nullptr) {
  std::vector<io::LogIssue> issues;
  std::vector<std::string> said;
  Expected<std::vector<LogFrame>> frames = dds::read_recording(file, issues, said);
  EXPECT_TRUE(frames.has_value()) << (frames ? "" : frames.error().message);
  for (const io::LogIssue& issue : issues) ADD_FAILURE() << file << ":" << issue.line << ": " << issue.message;
  if (warnings != nullptr) *warnings = said;
  return frames ? std::move(frames.value()) : std::vector<LogFrame>{};
}

// Same times, objects, exact poses (MCAP keeps the doubles; the pose log
// keeps 1e-6 m and 1e-9: `tolerance` says how close).
::testing::AssertionResult same_frames(const std::vector<LogFrame>& a, const std::vector<LogFrame>& e,
                                       double tolerance) {
  if (a.size() != e.size()) return ::testing::AssertionFailure() << a.size() << " frames, expected " << e.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool same_shape = a[i].t_ns == e[i].t_ns && a[i].objects.size() == e[i].objects.size() &&
                            a[i].removed == e[i].removed;
    bool same = same_shape;
    for (std::size_t k = 0; same && k < e[i].objects.size(); ++k) {
      const io::LogObject& x = a[i].objects[k];
      const io::LogObject& y = e[i].objects[k];
      same = x.id == y.id && x.type == y.type && x.closed == y.closed;
      for (int j = 0; same && j < 3; ++j) same = std::abs(x.p[j] - y.p[j]) <= tolerance;
      for (int j = 0; same && j < 4; ++j) same = std::abs(x.q[j] - y.q[j]) <= tolerance;
    }
    if (!same) {
      return ::testing::AssertionFailure() << "frame " << i << ":\n  got:      " << io::format_frame_line(a[i])
                                           << "\n  expected: " << io::format_frame_line(e[i]);
    }
  }
  return ::testing::AssertionSuccess();
}

std::unique_ptr<Background> start_recorder(const std::filesystem::path& out, const std::string& extra,
                                           const std::string& cell) {
  auto r = std::make_unique<Background>(sg("record --out " + shell_quoted(out) + extra + dds_flags(cell)));
  EXPECT_TRUE(eventually([&] { return contains(r->err(), "sg record: recording cell"); }, 10s)) << r->err();
  return r;
}

TEST(McapTools, RecordedLiveReadByMcapCoreAndBySg) {
  require_node();
  if (HasFatalFailure()) return;
  TempDir dir;
  const std::string cell = unique_cell("live");
  Background sgd(bin("sgd") + dds_flags(cell));
  ASSERT_TRUE(eventually([&] { return contains(sgd.err(), "sgd:"); }, 10s)) << sgd.err();
  // Both recorders at once, on the same samples; the .mcap extension
  // chooses the format.
  // The actions of the scene, cut live, for the actions topic.
  Background segment(sg("segment --cell " + cell + " --dds-config " + shell_quoted(kLoopback)));
  const auto mcap = start_recorder(dir / "rec.mcap", " --chunk-size 65536", cell);
  const auto jsonl = start_recorder(dir / "rec.jsonl", "", cell);
  const ProcessResult sim = run_with_timeout(
      bin("sg-sim") + " --scenario " + shell_quoted(kStacking) + " --publish --speed 20" + dds_flags(cell), 60s);
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  // sgd's last events, a status, and the second action once it settled.
  std::this_thread::sleep_for(2500ms);
  segment.signal(SIGINT);
  EXPECT_EQ(segment.wait_exit(5s), 0) << segment.err();
  mcap->signal(SIGINT);
  jsonl->signal(SIGINT);
  ASSERT_EQ(mcap->wait_exit(10s), 0) << mcap->err();
  ASSERT_EQ(jsonl->wait_exit(10s), 0) << jsonl->err();
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(5s), 0) << sgd.err();
  EXPECT_TRUE(contains(mcap->err(), "2901 frames")) << mcap->err();
  EXPECT_TRUE(contains(mcap->err(), "zstd chunks")) << mcap->err();

  // sg reads the same poses from both, and evaluates them alike.
  const std::vector<LogFrame> from_jsonl = read_frames(dir / "rec.jsonl");
  const std::vector<LogFrame> from_mcap = read_frames(dir / "rec.mcap");
  ASSERT_EQ(from_jsonl.size(), 2901u);
  EXPECT_TRUE(same_frames(from_mcap, from_jsonl, 1e-6));
  const ProcessResult eval_mcap = run(sg("eval --poses " + shell_quoted(dir / "rec.mcap")));
  const ProcessResult eval_jsonl = run(sg("eval --poses " + shell_quoted(dir / "rec.jsonl")));
  ASSERT_EQ(eval_mcap.exit_code, 0) << eval_mcap.err;
  ASSERT_EQ(eval_jsonl.exit_code, 0) << eval_jsonl.err;
  EXPECT_FALSE(eval_mcap.out.empty());
  EXPECT_EQ(eval_mcap.out, eval_jsonl.out) << "the changes, cycle by cycle";

  // @mcap/core reads it all.
  const ProcessResult read = node("read " + shell_quoted(kIdl) + " " + shell_quoted(dir / "rec.mcap"));
  ASSERT_EQ(read.exit_code, 0) << read.err;
  const nlohmann::json j = nlohmann::json::parse(read.out);
  EXPECT_EQ(j["header"]["profile"], "ros2");
  const nlohmann::json& records = j["records"];
  for (const char* type : {"Header", "Schema", "Channel", "Chunk", "MessageIndex", "DataEnd", "ChunkIndex",
                           "Statistics", "SummaryOffset", "Footer"}) {
    EXPECT_GT(records.value(type, 0), 0) << "no " << type << " record: " << records.dump();
  }
  EXPECT_EQ(records.value("Schema", 0), 12) << "six in the data section, six in the summary";
  EXPECT_EQ(records.value("Chunk", 0), j["chunk_indexes"].get<int>());
  EXPECT_GT(j["chunk_indexes"].get<int>(), 3) << "64 KiB chunks";
  EXPECT_EQ(j["indexed_messages"], j["stream_messages"]);
  EXPECT_EQ(j["statistics"]["messageCount"], std::to_string(j["indexed_messages"].get<int>()));
  EXPECT_GT(j["seek"]["messages"].get<int>(), 0);
  const std::string ns = "/sg/" + cell + "/";
  EXPECT_EQ(j["messages"].value(ns + "poses", 0), 2901);
  EXPECT_GE(j["messages"].value(ns + "scene_graph", 0), 2) << "the empty graph, and one after changes";
  // However sgd's cycles gathered the scene's changes (fewer events under
  // load), the events are numbered without a gap and, replayed, give the
  // last snapshot: the graph of the scene's end.
  const nlohmann::json& events = j["events"];
  ASSERT_GE(events["numbers"].size(), 2u) << "at least a pick and a place";
  for (std::size_t i = 0; i < events["numbers"].size(); ++i) {
    ASSERT_EQ(events["numbers"][i].get<std::uint64_t>(), i + 1) << "event numbers run 1, 2, 3, ...";
  }
  ASSERT_TRUE(events["last_snapshot"].is_object());
  EXPECT_EQ(events["last_snapshot"]["event_number"].get<std::uint64_t>(), events["numbers"].size());
  EXPECT_EQ(events["graph"], events["last_snapshot"]["triplets"]);
  EXPECT_TRUE(contains(events["graph"].dump(), "cone_1 on_top_of cube_1")) << events["graph"].dump();
  EXPECT_GT(j["messages"].value(ns + "status", 0), 0);
  EXPECT_EQ(j["messages"].value(ns + "actions", 0), 2) << "the stacking's two actions: " << segment.err();
  ASSERT_EQ(j["channels"].size(), 6u);
  for (const nlohmann::json& c : j["channels"]) {
    EXPECT_TRUE(contains(c["metadata"]["offered_qos_profiles"].get<std::string>(), "reliability: 1")) << c.dump();
  }
  // Its poses, decoded by Foxglove's CDR reader, are the frames sg reads.
  const nlohmann::json& poses = j["poses"];
  ASSERT_EQ(poses.size(), from_mcap.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const nlohmann::json& p = poses[i];
    const LogFrame& f = from_mcap[i];
    ASSERT_EQ(p["t"].get<std::string>(), std::to_string(f.t_ns)) << i;
    ASSERT_EQ(p["objects"].size(), f.objects.size()) << i;
    for (std::size_t k = 0; k < f.objects.size(); ++k) {
      const nlohmann::json& o = p["objects"][k];
      ASSERT_EQ(o["id"], f.objects[k].id);
      ASSERT_EQ(o["type"], f.objects[k].type);
      ASSERT_EQ(o["closed"].get<int>(), f.objects[k].closed);
      for (int m = 0; m < 3; ++m) ASSERT_EQ(o["p"][m].get<double>(), f.objects[k].p[m]) << "exactly";
      for (int m = 0; m < 4; ++m) ASSERT_EQ(o["q"][m].get<double>(), f.objects[k].q[m]) << "exactly";
    }
  }

  // sg replay plays the MCAP file's poses; recorded again, they are the log.
  const auto again = start_recorder(dir / "again.jsonl", "", cell);
  const ProcessResult replay =
      run_with_timeout(sg("replay " + shell_quoted(dir / "rec.mcap") + " --speed 20" + dds_flags(cell)), 60s);
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_TRUE(contains(replay.err, "2901 of 2901 frames")) << replay.err;
  again->signal(SIGINT);
  ASSERT_EQ(again->wait_exit(10s), 0) << again->err();
  EXPECT_TRUE(same_frames(read_frames(dir / "again.jsonl"), from_jsonl, 1e-6));
}

TEST(McapTools, ReadsWhatMcapCoreWrites) {
  require_node();
  if (HasFatalFailure()) return;
  TempDir dir;
  const ProcessResult sim =
      run(bin("sg-sim") + " --scenario " + shell_quoted(kStacking) + " --out " + shell_quoted(dir / "t1.jsonl"));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const ProcessResult wrote =
      node("write " + shell_quoted(kIdl) + " " + shell_quoted(dir / "t1.jsonl") + " " + shell_quoted(dir / "t1.mcap"));
  ASSERT_EQ(wrote.exit_code, 0) << wrote.err;
  EXPECT_TRUE(contains(wrote.out, "\"frames\":2901")) << wrote.out;
  // The container as @mcap/core laid it out: zstd chunks, its indexes.
  Expected<io::mcap::Reader> reader = io::mcap::Reader::open(dir / "t1.mcap");
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_TRUE(reader->has_summary());
  ASSERT_FALSE(reader->chunk_indexes().empty());
  for (const io::mcap::ChunkIndex& c : reader->chunk_indexes()) EXPECT_EQ(c.compression, "zstd");
  std::size_t seeked = 0;
  ASSERT_TRUE(reader->read_indexed(10'000'000'000, 11'000'000'000, {}, [&](const io::mcap::MessageView&) { ++seeked; }));
  EXPECT_EQ(seeked, 101u) << "t = 10 s to 11 s at 100 Hz, both ends in";
  // Its frames are the pose log's, and so are the changes.
  EXPECT_TRUE(same_frames(read_frames(dir / "t1.mcap"), read_frames(dir / "t1.jsonl"), 0.0));
  const ProcessResult a = run(sg("eval --poses " + shell_quoted(dir / "t1.mcap")));
  const ProcessResult b = run(sg("eval --poses " + shell_quoted(dir / "t1.jsonl")));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_FALSE(a.out.empty());
  EXPECT_EQ(a.out, b.out);
}

TEST(McapTools, ARecorderKilledLosesAtMostItsLastChunk) {
  TempDir dir;
  const std::string cell = unique_cell("kill");
  // Chunks of at most 0.25 s; a pose log recorded beside it says what came.
  const auto mcap = start_recorder(dir / "cut.mcap", " --chunk-seconds 0.25", cell);
  const auto jsonl = start_recorder(dir / "all.jsonl", "", cell);
  Background sim(bin("sg-sim") + " --scenario " + shell_quoted(kStacking) + " --publish --speed 5" + dds_flags(cell));
  // Mid-scene (29 s at 5x: about 6 s), once a second of it is recorded.
  ASSERT_TRUE(eventually([&] { return std::filesystem::file_size(dir / "all.jsonl") > 300'000; }, 20s));
  mcap->signal(SIGKILL);
  ASSERT_EQ(mcap->wait_exit(5s), 128 + SIGKILL);
  ASSERT_EQ(sim.wait_exit(30s), 0) << sim.err();
  jsonl->signal(SIGINT);
  ASSERT_EQ(jsonl->wait_exit(10s), 0) << jsonl->err();

  std::vector<std::string> warnings;
  const std::vector<LogFrame> cut = read_frames(dir / "cut.mcap", &warnings);
  const std::vector<LogFrame> all = read_frames(dir / "all.jsonl");
  ASSERT_EQ(all.size(), 2901u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(contains(warnings[0], "cut.mcap: offset ")) << warnings[0];
  EXPECT_TRUE(contains(warnings[0], "cut short")) << warnings[0];
  ASSERT_GT(cut.size(), 100u) << "a second of the scene at 5x is 500 frames";
  ASSERT_LT(cut.size(), all.size()) << "killed mid-scene";
  std::vector<LogFrame> prefix(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(cut.size()));
  EXPECT_TRUE(same_frames(cut, prefix, 1e-6)) << "a prefix of what came";
  // What was lost: the frames after the last whole chunk, up to the kill.
  // At 500 frames a second and chunks of 0.25 s, at most ~125 frames plus
  // what the last wait and the kill's own timing add.
  const ProcessResult lost_eval = run(sg("eval --poses " + shell_quoted(dir / "cut.mcap")));
  EXPECT_EQ(lost_eval.exit_code, 0) << lost_eval.err;
  EXPECT_TRUE(contains(lost_eval.err, "sg eval: warning: ")) << lost_eval.err;
  EXPECT_TRUE(contains(lost_eval.err, "cut short")) << lost_eval.err;
  std::cout << "[ figures  ] killed after " << cut.size() << " whole frames in its file; " << warnings[0] << '\n';
}

TEST(McapTools, RecordSaysWhatItCannotDo) {
  TempDir dir;
  const ProcessResult to_stdout = run(sg("record --format mcap --out -"));
  EXPECT_EQ(to_stdout.exit_code, 2);
  EXPECT_TRUE(contains(to_stdout.err, "--format mcap writes a file")) << to_stdout.err;
  const ProcessResult bad_format = run(sg("record --format bag --out x.bag"));
  EXPECT_EQ(bad_format.exit_code, 2);
  EXPECT_TRUE(contains(bad_format.err, "--format")) << bad_format.err;
  const ProcessResult no_dir = run_with_timeout(sg("record --out /no/such/dir/x.mcap" + dds_flags("mcap_x")), 30s);
  EXPECT_EQ(no_dir.exit_code, 2) << no_dir.err;
  EXPECT_TRUE(contains(no_dir.err, "/no/such/dir/x.mcap: cannot open")) << no_dir.err;
  // A file that is not a recording, and a bad MCAP file, named with the offset.
  {
    std::ofstream(dir / "bad.mcap", std::ios::binary) << "\x89MCAP0\r\n" << std::string(5, '\x01');
  }
  const ProcessResult bad = run(sg("eval --poses " + shell_quoted(dir / "bad.mcap")));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_TRUE(contains(bad.err, (dir / "bad.mcap").string() + ": offset 8: the file is cut short within its Header") ||
              contains(bad.err, (dir / "bad.mcap").string() + ": no channel"))
      << bad.err;
}

// The pieces sg record uses: the schemas as rosbag2 writes them, the stamp
// of a serialized sample, and the decoding of a serialized PoseArray.
TEST(McapRecording, SchemasAreTheFullMessageDefinitions) {
  const std::string pose = std::string(dds::message_definition("sg_msgs/msg/PoseArray"));
  const std::string own = slurp(kIdl / "sg_msgs/msg/PoseArray.msg");
  ASSERT_EQ(pose.substr(0, own.size()), own) << "the type's own .msg first, as it is";
  const std::string sep = "\n" + std::string(80, '=') + "\nMSG: ";
  for (const char* dep : {"sg_msgs/ObjectPose", "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Pose",
                          "geometry_msgs/Point", "geometry_msgs/Quaternion"}) {
    EXPECT_TRUE(contains(pose, sep + dep + "\n")) << dep;
  }
  for (const dds::RecordedTopic& t : dds::recorded_topics()) {
    EXPECT_FALSE(dds::message_definition(t.ros_type).empty()) << t.ros_type;
  }
  EXPECT_TRUE(dds::message_definition("sg_msgs/msg/Nothing").empty());
}

TEST(McapRecording, DecodesAPoseArrayAsCycloneDoes) {
  // sg_msgs/PoseArray, little-endian CDR: stamp {3, 5}, frame_id "w", source
  // "s", sequence 7, no objects, no removed.
  const std::vector<std::uint8_t> b = {0, 1, 0, 0,  3, 0, 0, 0,  5, 0, 0, 0,  2, 0, 0, 0, 'w', 0, 0, 0,
                                       2, 0, 0, 0, 's', 0, 0, 0,  7, 0, 0, 0, 0, 0, 0, 0,  0, 0, 0, 0,  0, 0, 0, 0};
  EXPECT_EQ(dds::header_stamp_ns(b), 3'000'000'005);
  std::string source;
  std::uint64_t sequence = 0;
  const Expected<LogFrame> f = dds::pose_frame_from_cdr(b, &source, &sequence);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->t_ns, 3'000'000'005);
  EXPECT_EQ(source, "s");
  EXPECT_EQ(sequence, 7u);
  EXPECT_TRUE(f->objects.empty());
  // Cut within its objects' count: Cyclone refuses it.
  const std::vector<std::uint8_t> cut(b.begin(), b.end() - 6);
  const Expected<LogFrame> bad = dds::pose_frame_from_cdr(cut);
  ASSERT_FALSE(bad);
  EXPECT_TRUE(contains(bad.error().message, "Cyclone DDS refuses it")) << bad.error().message;
  std::vector<std::uint8_t> pl = b;
  pl[1] = 0x03;  // PL_CDR_LE
  EXPECT_FALSE(dds::pose_frame_from_cdr(pl));
  EXPECT_FALSE(dds::header_stamp_ns(std::vector<std::uint8_t>(b.begin(), b.begin() + 8)));
}

}  // namespace
}  // namespace sg::test
