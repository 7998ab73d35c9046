// sg on the wire as ROS 2 sees it, with no ROS 2 distribution installed:
// (1) an endpoint made the way rmw_cyclonedds makes its own
// (rmw_style_endpoint.hpp) and sgd, in another process, match in both
// directions; its poses drive the thesis stacking scene to state 7 and it
// receives the graph (also as a late joiner), the numbered events and the
// status; (2) the serialised samples sgd writes decode, with the .msg files sg
// ships, by a ROS 2 CDR deserialiser sg did not write (Foxglove's
// @foxglove/rosmsg + @foxglove/rosmsg2-serialization, under Node); and poses
// that Foxglove's serialiser encodes drive sgd; (1b) the actions that sg
// segment --cell publishes reach such a node and decode the same way.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "rmw_style_endpoint.hpp"
#include "sg/io/pose_log.hpp"
#include "sg_msgs.h"
#include "thesis_states.hpp"

namespace sg::test {
namespace {

using ros2::QosProfile;
using ros2::RmwStyleEndpoint;
using Bytes = std::vector<std::uint8_t>;
using namespace std::chrono_literals;

const std::filesystem::path kSourceDir = SG_SOURCE_DIR;
const std::filesystem::path kDds = kSourceDir / "config/dds/loopback.xml";
const std::filesystem::path kIdl = kSourceDir / "idl";
const std::filesystem::path kNodeDir = kSourceDir / "tests/ros2/node";
// The poses go out at this many times the scene's speed (29 s of scene in
// under 3 s); sgd takes the scene's time from the stamps.
constexpr double kSpeed = 10.0;
constexpr const char* kSource = "ros2_node";

std::string cell_for(const std::string& test) { return "ros2_" + test + "_" + std::to_string(getpid()); }

// --- sgd -------------------------------------------------------------------

class Sgd {
 public:
  explicit Sgd(const std::string& name)
      : cell_(cell_for(name)),
        process_(bin("sgd") + " --cell " + cell_ + " --dds-config " + shell_quoted(kDds)) {}
  [[nodiscard]] const std::string& cell() const { return cell_; }
  Background& process() { return process_; }
  // Its pid (Background runs it through `exec`, but does not say the pid):
  // the process whose command line is sgd with this test's cell.
  int pid() const {
    for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::string cmdline = slurp(entry.path() / "cmdline");
      std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
      if (cmdline.find("sgd --cell " + cell_ + " ") != std::string::npos) return std::stoi(name);
    }
    return -1;
  }
  void stop() {
    process_.signal(SIGTERM);
    EXPECT_EQ(process_.wait_exit(3s), 0) << process_.err();
  }

 private:
  std::string cell_;
  Background process_;
};

// --- the rmw-style endpoint on one cell's topics ------------------------------

std::string ros_topic(const std::string& cell, const char* leaf) { return "/sg/" + cell + "/" + leaf; }

struct CellTopics {
  explicit CellTopics(RmwStyleEndpoint& ep, const std::string& cell)
      : poses(ep.topic(ros_topic(cell, "poses"), sg_msgs_msg_dds__PoseArray__desc)),
        graph(ep.topic(ros_topic(cell, "scene_graph"), sg_msgs_msg_dds__SceneGraph__desc)),
        events(ep.topic(ros_topic(cell, "scene_graph_events"), sg_msgs_msg_dds__SceneGraphEvent__desc)),
        status(ep.topic(ros_topic(cell, "status"), sg_msgs_msg_dds__Status__desc)),
        diagnostics(ep.topic("/diagnostics", diagnostic_msgs_msg_dds__DiagnosticArray__desc)) {}
  dds_entity_t poses, graph, events, status, diagnostics;
};

// The ROS 2 QoS a node asks for on each topic: poses with the default profile;
// the graph and the status latched (reliable, transient-local, depth 1);
// events reliable with room for a burst of them (a subscriber that keeps up
// needs little; 256 as sg's own writer keeps).
const QosProfile kPosesQos = QosProfile::ros_default();
const QosProfile kGraphQos = QosProfile::latched(1);
const QosProfile kEventsQos{false, 256, true, false, {}};
const QosProfile kStatusQos = QosProfile::latched(1);
const QosProfile kDiagnosticsQos = QosProfile::ros_default();

// Takes every valid sample of type T (loaned) from `reader`.
template <typename T, typename F>
void take_all(dds_entity_t reader, F&& fn) {
  constexpr int kBatch = 16;
  void* samples[kBatch] = {nullptr};
  dds_sample_info_t infos[kBatch];
  while (true) {
    const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) fn(*static_cast<const T*>(samples[i]));
    }
    dds_return_loan(reader, samples, n);
  }
}

std::string fact(const char* s, const char* r, const char* o) {
  return std::strcmp(s, o) == 0 ? std::string(s) + " " + r : std::string(s) + " " + r + " " + o;
}
Graph facts_of(const dds_sequence_sg_msgs_msg_dds__Triplet_& seq) {
  Graph g;
  for (uint32_t i = 0; i < seq._length; ++i) g.insert(fact(seq._buffer[i].subject_, seq._buffer[i].relation_, seq._buffer[i].object_));
  return g;
}
std::int64_t ns_of(const builtin_interfaces_msg_dds__Time_& t) { return std::int64_t{t.sec_} * 1000000000 + t.nanosec_; }

struct GraphSample {
  std::uint64_t run_id = 0, cycle = 0, event_number = 0;
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  Graph facts;
};
GraphSample graph_of(const sg_msgs_msg_dds__SceneGraph_& m) {
  return {m.run_id_, m.cycle_, m.event_number_, ns_of(m.header_.stamp_), m.header_.frame_id_, facts_of(m.triplets_)};
}
struct EventSample {
  std::uint64_t run_id = 0, event_number = 0, cycle = 0;
  std::int64_t stamp_ns = 0;
  Graph added, removed;
};
EventSample event_of(const sg_msgs_msg_dds__SceneGraphEvent_& m) {
  return {m.run_id_, m.event_number_, m.cycle_, ns_of(m.header_.stamp_), facts_of(m.added_), facts_of(m.removed_)};
}
struct StatusSample {
  std::uint64_t run_id = 0, frames_received = 0, input_errors = 0, incompatible_qos = 0, cycles = 0;
  std::int32_t pid = 0;
  std::int64_t stamp_ns = 0;
  std::string host, frame_id;
  std::optional<sg_msgs_msg_dds__SourceStatus_> source;  // kSource's
};
StatusSample status_of(const sg_msgs_msg_dds__Status_& m) {
  StatusSample s{m.run_id_, m.frames_received_, m.input_errors_, m.incompatible_qos_, m.cycles_,
                 m.pid_,    ns_of(m.header_.stamp_), m.host_, m.header_.frame_id_, std::nullopt};
  for (uint32_t i = 0; i < m.sources_._length; ++i) {
    if (std::string(m.sources_._buffer[i].name_) == kSource) s.source = m.sources_._buffer[i];
  }
  return s;
}

// --- the stacking scene's frames -----------------------------------------------

std::vector<io::LogFrame> stacking_frames(const TempDir& dir) {
  const std::filesystem::path log = dir / "poses.jsonl";
  const ProcessResult sim = run(bin("sg-sim") + " --scenario " +
                                shell_quoted(scenario_path("thesis_test1_stacking.toml")) + " --out " + shell_quoted(log));
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  std::vector<io::LogIssue> issues;
  Expected<std::vector<io::LogFrame>> frames = io::read_pose_log(log, issues);
  EXPECT_TRUE(frames && !frames->empty() && issues.empty());
  return frames ? *frames : std::vector<io::LogFrame>{};
}

// A PoseArray_ of one frame as a ROS 2 node would fill it (the strings
// point into `frame`).
struct PoseArrayFill {
  std::vector<sg_msgs_msg_dds__ObjectPose_> objects;
  std::vector<char*> removed;
  sg_msgs_msg_dds__PoseArray_ msg{};
  PoseArrayFill(io::LogFrame& frame, std::uint64_t sequence_number) {
    static char kWorld[] = "world";
    static char kSourceName[] = "ros2_node";
    std::int64_t sec = frame.t_ns / 1000000000, nsec = frame.t_ns % 1000000000;
    if (nsec < 0) nsec += 1000000000, --sec;
    msg.header_.stamp_ = {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(nsec)};
    msg.header_.frame_id_ = kWorld;
    msg.source_ = kSourceName;
    msg.sequence_number_ = sequence_number;
    for (io::LogObject& o : frame.objects) {
      sg_msgs_msg_dds__ObjectPose_ p{};
      p.id_ = o.id.data();
      p.type_ = o.type.data();
      p.pose_.position_ = {o.p[0], o.p[1], o.p[2]};
      p.pose_.orientation_ = {o.q[0], o.q[1], o.q[2], o.q[3]};
      p.closed_ = static_cast<std::uint8_t>(o.closed);  // int8 on the wire, -1 = CLOSED_UNKNOWN
      objects.push_back(p);
    }
    for (std::string& r : frame.removed) removed.push_back(r.data());
    msg.objects_ = {static_cast<uint32_t>(objects.size()), static_cast<uint32_t>(objects.size()), objects.data(), false};
    msg.removed_ = {static_cast<uint32_t>(removed.size()), static_cast<uint32_t>(removed.size()), removed.data(), false};
  }
};

// Calls write(i) for frames 0..n-1 at kSpeed times the pace of their stamps,
// and idle() in between.
template <typename Write, typename Idle>
void paced(const std::vector<std::int64_t>& stamps_ns, Write&& write, Idle&& idle) {
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < stamps_ns.size(); ++i) {
    const auto due = start + std::chrono::nanoseconds(
                                 static_cast<std::int64_t>(static_cast<double>(stamps_ns[i] - stamps_ns[0]) / kSpeed));
    if (i % 25 == 0) idle();
    std::this_thread::sleep_until(due);
    write(i);
  }
  idle();
}

// Waits until every endpoint has matched a peer; says which did not.
void expect_matched(std::initializer_list<std::pair<const char*, dds_entity_t>> writers,
                    std::initializer_list<std::pair<const char*, dds_entity_t>> readers, Sgd& sgd) {
  const bool all = eventually(
      [&] {
        for (const auto& [name, w] : writers) if (ros2::matched_readers(w) < 1) return false;
        for (const auto& [name, r] : readers) if (ros2::matched_writers(r) < 1) return false;
        return true;
      },
      20s);
  std::string which;
  for (const auto& [name, w] : writers) if (ros2::matched_readers(w) < 1) which += std::string(" ") + name;
  for (const auto& [name, r] : readers) if (ros2::matched_writers(r) < 1) which += std::string(" ") + name;
  ASSERT_TRUE(all) << "not matched with sgd within 20 s:" << which << "\nsgd said:\n" << sgd.process().err();
}

// The type name and data representations a matched remote endpoint announced.
struct Peer {
  std::string topic, type;
  std::vector<dds_data_representation_id_t> representations;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
};
std::vector<Peer> peers(dds_entity_t entity, bool of_writer) {
  dds_instance_handle_t handles[16];
  const dds_return_t n = of_writer ? dds_get_matched_subscriptions(entity, handles, 16)
                                   : dds_get_matched_publications(entity, handles, 16);
  std::vector<Peer> out;
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, 16); ++i) {
    dds_builtintopic_endpoint_t* e = of_writer ? dds_get_matched_subscription_data(entity, handles[i])
                                               : dds_get_matched_publication_data(entity, handles[i]);
    if (e == nullptr) continue;
    Peer p{e->topic_name, e->type_name, {}, DDS_DURABILITY_VOLATILE, DDS_RELIABILITY_BEST_EFFORT};
    uint32_t nrep = 0;
    dds_data_representation_id_t* reps = nullptr;
    if (dds_qget_data_representation(e->qos, &nrep, &reps)) {
      p.representations.assign(reps, reps + nrep);
      dds_free(reps);
    }
    dds_qget_durability(e->qos, &p.durability);
    dds_duration_t blocking = 0;
    dds_qget_reliability(e->qos, &p.reliability, &blocking);
    out.push_back(p);
    dds_builtintopic_free_endpoint(e);
  }
  return out;
}

// --- Node and Foxglove ------------------------------------------------------------

// Fails the test (never skips it) when Node or the npm packages are missing.
void require_node() {
  const ProcessResult node = run("node --version");
  ASSERT_EQ(node.exit_code, 0) << "Node.js is missing (`node --version` failed: " << node.err
                               << "). scripts/install-deps installs it (Debian packages nodejs, npm) and runs "
                                  "`npm ci` in tests/ros2/node.";
  ASSERT_TRUE(std::filesystem::exists(kNodeDir / "node_modules/@foxglove/rosmsg2-serialization/package.json") &&
              std::filesystem::exists(kNodeDir / "node_modules/@foxglove/rosmsg/package.json"))
      << "the npm packages of tests/ros2/node are not installed: run `npm ci` in " << kNodeDir
      << " (scripts/install-deps does, when npm is there).";
}

std::string node_script(const std::string& args) {
  return "node " + shell_quoted(kNodeDir / "ros2_wire.mjs") + " " + args;
}

void write_file(const std::filesystem::path& p, const Bytes& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

Graph facts_of_json(const nlohmann::json& triplets) {
  Graph g;
  for (const auto& t : triplets) {
    g.insert(fact(t.at("subject").get<std::string>().c_str(), t.at("relation").get<std::string>().c_str(),
                  t.at("object").get<std::string>().c_str()));
  }
  return g;
}
std::int64_t ns_of_json(const nlohmann::json& stamp) {
  return stamp.at("sec").get<std::int64_t>() * 1000000000 + stamp.at("nanosec").get<std::int64_t>();
}

// ===================================================================================

// The endpoint's topics are what rmw_cyclonedds would make: keyless, no type
// information, XCDR1 only, rosidl's type names and ROS 2's topic names.
TEST(Ros2Wire, EndpointTopicsAreMadeAsRmwCycloneddsMakesThem) {
  RmwStyleEndpoint ep(kDds);
  CellTopics topics(ep, "thesis_cell");
  const dds_topic_descriptor_t& d = ep.descriptor_of(topics.poses);
  EXPECT_EQ(d.m_nkeys, 0u);
  EXPECT_EQ(d.m_flagset & DDS_TOPIC_XTYPES_METADATA, 0u);
  EXPECT_EQ(d.type_information.sz, 0u);
  EXPECT_EQ(d.type_mapping.sz, 0u);
  EXPECT_STREQ(d.m_typename, "sg_msgs::msg::dds_::PoseArray_");
  EXPECT_NE(sg_msgs_msg_dds__PoseArray__desc.m_flagset & DDS_TOPIC_XTYPES_METADATA, 0u)
      << "idlc's own descriptor carries type information (what the copy drops)";
  char name[128];
  ASSERT_GE(dds_get_name(topics.poses, name, sizeof name), 0);
  EXPECT_STREQ(name, "rt/sg/thesis_cell/poses");
  ASSERT_GE(dds_get_name(topics.diagnostics, name, sizeof name), 0);
  EXPECT_STREQ(name, "rt/diagnostics");
  ASSERT_GE(dds_get_type_name(topics.graph, name, sizeof name), 0);
  EXPECT_STREQ(name, "sg_msgs::msg::dds_::SceneGraph_");
  const dds_entity_t w = ep.writer(topics.poses, kPosesQos);
  const dds_entity_t r = ep.reader(topics.graph, kGraphQos);
  EXPECT_EQ(ros2::data_representations(w), std::vector<dds_data_representation_id_t>{DDS_DATA_REPRESENTATION_XCDR1});
  EXPECT_EQ(ros2::data_representations(r), std::vector<dds_data_representation_id_t>{DDS_DATA_REPRESENTATION_XCDR1});
  dds_typeinfo_t* info = nullptr;
  EXPECT_NE(dds_get_typeinfo(topics.poses, &info), DDS_RETCODE_OK) << "the topic announces type information";
  if (info != nullptr) dds_free_typeinfo(info);
}

// Without sgd: the endpoint against a participant made as sg's DDS layer
// makes its own (idlc's descriptor as it is, with type information; XCDR1
// writer), in this process. Raw CDR out of dds_takecdr is the 4-byte
// encapsulation header and the sample; raw CDR into dds_writecdr arrives as
// the sample; bytes Cyclone cannot read are refused.
TEST(Ros2Wire, EndpointRoundTripsSerializedSamplesWithAnIdlcPeer) {
  RmwStyleEndpoint ep(kDds);
  const std::string cell = cell_for("roundtrip");
  CellTopics topics(ep, cell);
  const dds_entity_t peer = dds_create_participant(0, nullptr, nullptr);
  ASSERT_GT(peer, 0);
  const dds_entity_t peer_poses = dds_create_topic(peer, &sg_msgs_msg_dds__PoseArray__desc,
                                                   ("rt/sg/" + cell + "/poses").c_str(), nullptr, nullptr);
  ASSERT_GT(peer_poses, 0);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  const dds_entity_t peer_writer = dds_create_writer(peer, peer_poses, q, nullptr);
  const dds_data_representation_id_t both[] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(q, 2, both);
  const dds_entity_t peer_reader = dds_create_reader(peer, peer_poses, q, nullptr);
  dds_delete_qos(q);
  ASSERT_GT(peer_writer, 0);
  ASSERT_GT(peer_reader, 0);
  const dds_entity_t raw_reader = ep.reader(topics.poses, QosProfile{false, 64, true, false, {}});
  const dds_entity_t raw_writer = ep.writer(topics.poses, kPosesQos);
  ASSERT_TRUE(eventually([&] { return ros2::matched_readers(peer_writer) >= 1 && ros2::matched_writers(peer_reader) >= 1 &&
                                      ros2::matched_readers(raw_writer) >= 1; }, 10s));

  io::LogFrame frame{1'500'000'000, {{"cube_1", "cube", {0.1, 0.2, 0.025}, {0, 0, 0, 1}, -1}}, 0, {"cone_9"}};
  PoseArrayFill fill(frame, 7);
  ASSERT_EQ(dds_write(peer_writer, &fill.msg), DDS_RETCODE_OK);
  std::vector<Bytes> got;
  ASSERT_TRUE(eventually([&] {
    for (Bytes& b : RmwStyleEndpoint::take_serialized(raw_reader)) got.push_back(std::move(b));
    return !got.empty();
  }, 5s));
  const Bytes& b = got.front();
  ASSERT_GE(b.size(), 16u);
  EXPECT_EQ(b[0], 0x00);
  EXPECT_EQ(b[1], 0x01) << "CDR_LE (XCDR1, little-endian) encapsulation";
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::memcpy(&sec, &b[4], 4);
  std::memcpy(&nanosec, &b[8], 4);
  EXPECT_EQ(sec, 1);
  EXPECT_EQ(nanosec, 500000000u);

  // Back through the raw writer: the peer reads it as a sample (its own
  // writer's sample arrives there too; pick ours by sequence number).
  take_all<sg_msgs_msg_dds__PoseArray_>(peer_reader, [](const auto&) {});
  Bytes changed = b;
  const std::uint64_t seq = 4242;
  // After the 4-byte encapsulation header, CDR offsets: stamp 0-7,
  // frame_id "world" 8-17 (length, 6 bytes), source "ros2_node" 20-33, then
  // sequence_number aligned to 8: at 40, byte 44 of the message.
  std::memcpy(&changed[44], &seq, 8);
  RmwStyleEndpoint::write_serialized(raw_writer, changed);
  std::optional<io::LogFrame> echoed;
  std::uint64_t echoed_seq = 0;
  std::string echoed_source;
  ASSERT_TRUE(eventually([&] {
    take_all<sg_msgs_msg_dds__PoseArray_>(peer_reader, [&](const sg_msgs_msg_dds__PoseArray_& m) {
      if (m.sequence_number_ != seq) return;
      echoed_seq = m.sequence_number_;
      echoed_source = m.source_;
      io::LogFrame f;
      f.t_ns = ns_of(m.header_.stamp_);
      for (uint32_t i = 0; i < m.objects_._length; ++i) {
        const auto& o = m.objects_._buffer[i];
        f.objects.push_back({o.id_, o.type_, {o.pose_.position_.x_, o.pose_.position_.y_, o.pose_.position_.z_},
                             {o.pose_.orientation_.x_, o.pose_.orientation_.y_, o.pose_.orientation_.z_, o.pose_.orientation_.w_},
                             static_cast<std::int8_t>(o.closed_)});
      }
      for (uint32_t i = 0; i < m.removed_._length; ++i) f.removed.emplace_back(m.removed_._buffer[i]);
      echoed = f;
    });
    return echoed.has_value();
  }, 5s));
  EXPECT_EQ(echoed_source, "ros2_node");
  EXPECT_EQ(echoed->t_ns, 1'500'000'000);
  ASSERT_EQ(echoed->objects.size(), 1u);
  EXPECT_EQ(echoed->objects[0].id, "cube_1");
  EXPECT_EQ(echoed->objects[0].p[1], 0.2);
  EXPECT_EQ(echoed->objects[0].closed, -1);
  EXPECT_EQ(echoed->removed, std::vector<std::string>{"cone_9"});

  // A string length running past the end: Cyclone's reader of the type refuses it.
  Bytes broken = b;
  const std::uint32_t huge = 100000;
  std::memcpy(&broken[12], &huge, 4);  // frame_id's length
  EXPECT_THROW(RmwStyleEndpoint::write_serialized(raw_writer, broken), std::runtime_error);
  dds_delete(peer);
}

// (1) The rmw-style endpoint publishes the stacking scene (typed samples,
// Cyclone's CDR of idlc's ops, announced the rmw way) to sgd and follows the
// graph, the events and the status to state 7.
TEST(Ros2Wire, RmwStyleEndpointDrivesSgdToState7) {
  TempDir dir;
  std::vector<io::LogFrame> frames = stacking_frames(dir);
  ASSERT_FALSE(frames.empty());
  Sgd sgd("state7");
  RmwStyleEndpoint ep(kDds);
  CellTopics topics(ep, sgd.cell());
  const dds_entity_t poses = ep.writer(topics.poses, kPosesQos);
  const dds_entity_t graph = ep.reader(topics.graph, kGraphQos);
  const dds_entity_t events = ep.reader(topics.events, kEventsQos);
  const dds_entity_t status = ep.reader(topics.status, kStatusQos);
  expect_matched({{"poses writer", poses}}, {{"scene_graph reader", graph}, {"events reader", events}, {"status reader", status}}, sgd);
  if (HasFatalFailure()) return;

  std::vector<GraphSample> graphs;
  std::vector<EventSample> evs;
  std::vector<StatusSample> statuses;
  auto drain = [&] {
    take_all<sg_msgs_msg_dds__SceneGraph_>(graph, [&](const auto& m) { graphs.push_back(graph_of(m)); });
    take_all<sg_msgs_msg_dds__SceneGraphEvent_>(events, [&](const auto& m) { evs.push_back(event_of(m)); });
    take_all<sg_msgs_msg_dds__Status_>(status, [&](const auto& m) { statuses.push_back(status_of(m)); });
  };
  // sgd's first graph (empty, before any pose) reaches a subscriber that
  // matched: transient-local.
  ASSERT_TRUE(eventually([&] { drain(); return !graphs.empty(); }, 15s)) << sgd.process().err();

  std::vector<std::int64_t> stamps;
  for (const auto& f : frames) stamps.push_back(f.t_ns);
  paced(stamps, [&](std::size_t i) {
    PoseArrayFill fill(frames[i], i + 1);
    ASSERT_EQ(dds_write(poses, &fill.msg), DDS_RETCODE_OK);
  }, drain);
  const std::uint64_t n = frames.size();
  const bool done = eventually([&] {
    drain();
    return !graphs.empty() && graphs.back().facts == kTest1.back() && !statuses.empty() && statuses.back().source &&
           statuses.back().source->frames_ == n;
  }, 30s);
  ASSERT_TRUE(done) << "last graph:\n" << (graphs.empty() ? std::string("(none)") : show(graphs.back().facts))
                    << "statuses: " << statuses.size() << "\nsgd said:\n" << sgd.process().err();

  // The events: one run, numbered 1, 2, 3, ... without gaps, and from the
  // first snapshot they replay the scene through all seven states to the
  // last snapshot.
  const GraphSample& first = graphs.front();
  const GraphSample& last = graphs.back();
  EXPECT_NE(last.run_id, 0u);
  EXPECT_EQ(last.frame_id, "world");
  ASSERT_FALSE(evs.empty());
  Evaluation replay;
  Graph g = first.facts;
  std::uint64_t expected_number = first.event_number + 1;
  for (const EventSample& e : evs) {
    EXPECT_EQ(e.run_id, last.run_id);
    if (e.event_number <= first.event_number) continue;  // already folded into the first snapshot
    EXPECT_EQ(e.event_number, expected_number) << "a gap in the event numbers";
    expected_number = e.event_number + 1;
    for (const auto& f : e.removed) EXPECT_EQ(g.erase(f), 1u) << f;
    for (const auto& f : e.added) EXPECT_TRUE(g.insert(f).second) << f;
    replay.graphs.emplace_back(static_cast<double>(e.stamp_ns) * 1e-9, g);
  }
  EXPECT_EQ(evs.front().event_number, 1u) << "the endpoint matched before the first pose: it saw every event";
  EXPECT_EQ(evs.back().event_number, last.event_number);
  EXPECT_EQ(evs.back().stamp_ns, last.stamp_ns) << "the graph and its last event stand after the same cycle";
  EXPECT_EQ(evs.back().cycle, last.cycle);
  EXPECT_EQ(g, kTest1.back());
  expect_passes_through(replay, kTest1);

  // The status decodes: this run, this sgd, our source's frames all taken.
  const StatusSample& st = statuses.back();
  EXPECT_NE(st.run_id, 0u);
  EXPECT_EQ(st.run_id, last.run_id);
  EXPECT_EQ(st.pid, sgd.pid());
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  EXPECT_EQ(st.host, host);
  EXPECT_EQ(st.frame_id, "");
  EXPECT_GT(st.cycles, 0u);
  EXPECT_EQ(st.frames_received, n);
  EXPECT_EQ(st.input_errors, 0u);
  EXPECT_EQ(st.incompatible_qos, 0u) << "sgd saw an endpoint of its cell whose QoS it cannot match";
  ASSERT_TRUE(st.source.has_value());
  EXPECT_EQ(st.source->frames_lost_, 0u);
  EXPECT_EQ(st.source->frames_refused_, 0u);
  EXPECT_EQ(st.source->objects_refused_, 0u);
  EXPECT_EQ(st.source->last_sequence_number_, n);
  EXPECT_EQ(ns_of(st.source->last_stamp_), frames.back().t_ns);

  // Matched both ways, and what each side announced: sgd's reader of the
  // poses and its writers take our type names and XCDR1.
  const std::vector<Peer> poses_readers = peers(poses, true);
  ASSERT_EQ(poses_readers.size(), 1u) << "sgd's reader of the poses, and no other";
  for (const Peer& p : poses_readers) {
    EXPECT_EQ(p.topic, "rt/sg/" + sgd.cell() + "/poses");
    EXPECT_EQ(p.type, "sg_msgs::msg::dds_::PoseArray_");
    EXPECT_EQ(p.reliability, DDS_RELIABILITY_RELIABLE);
    EXPECT_NE(std::find(p.representations.begin(), p.representations.end(), DDS_DATA_REPRESENTATION_XCDR1),
              p.representations.end());
  }
  const std::vector<Peer> graph_writers = peers(graph, false);
  ASSERT_EQ(graph_writers.size(), 1u);
  EXPECT_EQ(graph_writers[0].type, "sg_msgs::msg::dds_::SceneGraph_");
  EXPECT_EQ(graph_writers[0].durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  EXPECT_EQ(graph_writers[0].representations, std::vector<dds_data_representation_id_t>{DDS_DATA_REPRESENTATION_XCDR1})
      << "rmw_cyclonedds reads XCDR1 only";
  const std::vector<Peer> event_writers = peers(events, false), status_writers = peers(status, false);
  ASSERT_EQ(event_writers.size(), 1u);
  ASSERT_EQ(status_writers.size(), 1u);
  EXPECT_EQ(event_writers[0].type, "sg_msgs::msg::dds_::SceneGraphEvent_");
  EXPECT_EQ(status_writers[0].type, "sg_msgs::msg::dds_::Status_");
  EXPECT_EQ(status_writers[0].durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  EXPECT_GE(ros2::matched_readers(poses), 1);
  EXPECT_GE(ros2::matched_writers(graph), 1);

  // A node that joins now gets the current graph at once (transient-local).
  RmwStyleEndpoint late(kDds);
  const dds_entity_t late_graph =
      late.reader(late.topic(ros_topic(sgd.cell(), "scene_graph"), sg_msgs_msg_dds__SceneGraph__desc), kGraphQos);
  std::vector<GraphSample> late_graphs;
  ASSERT_TRUE(eventually([&] {
    take_all<sg_msgs_msg_dds__SceneGraph_>(late_graph, [&](const auto& m) { late_graphs.push_back(graph_of(m)); });
    return !late_graphs.empty();
  }, 15s));
  EXPECT_EQ(late_graphs.size(), 1u);
  EXPECT_EQ(late_graphs.front().facts, kTest1.back());
  EXPECT_EQ(late_graphs.front().event_number, last.event_number);
  EXPECT_EQ(late_graphs.front().run_id, last.run_id);
  sgd.stop();
}

// (2a) sgd's serialised samples, taken as rmw_cyclonedds takes them
// (dds_takecdr), decode with Foxglove's ROS 2 reader from the shipped .msg
// files, field for field as the typed samples say.
TEST(Ros2Wire, FoxgloveDecodesSgdSamples) {
  require_node();
  if (HasFatalFailure()) return;
  TempDir dir;
  std::vector<io::LogFrame> frames = stacking_frames(dir);
  ASSERT_GT(frames.size(), 100u);
  frames.resize(100);  // the scene's first second: state 1
  Sgd sgd("foxglove_decode");
  RmwStyleEndpoint ep(kDds);
  CellTopics topics(ep, sgd.cell());
  const dds_entity_t poses = ep.writer(topics.poses, kPosesQos);
  // Each topic twice: typed (what the sample says) and serialised.
  const dds_entity_t graph = ep.reader(topics.graph, kGraphQos), graph_raw = ep.reader(topics.graph, kGraphQos);
  const dds_entity_t events = ep.reader(topics.events, kEventsQos), events_raw = ep.reader(topics.events, kEventsQos);
  const dds_entity_t status = ep.reader(topics.status, kStatusQos), status_raw = ep.reader(topics.status, kStatusQos);
  const dds_entity_t diag_raw = ep.reader(topics.diagnostics, QosProfile{false, 64, true, false, {}});
  expect_matched({{"poses writer", poses}},
                 {{"scene_graph reader", graph_raw}, {"events reader", events_raw}, {"status reader", status_raw},
                  {"diagnostics reader", diag_raw}},
                 sgd);
  if (HasFatalFailure()) return;

  std::vector<GraphSample> graphs;
  std::vector<EventSample> evs;
  std::vector<StatusSample> statuses;
  std::vector<Bytes> raw_graphs, raw_events, raw_statuses, raw_diags;
  auto append = [](std::vector<Bytes>& to, std::vector<Bytes> from) {
    for (Bytes& b : from) to.push_back(std::move(b));
  };
  auto drain = [&] {
    take_all<sg_msgs_msg_dds__SceneGraph_>(graph, [&](const auto& m) { graphs.push_back(graph_of(m)); });
    take_all<sg_msgs_msg_dds__SceneGraphEvent_>(events, [&](const auto& m) { evs.push_back(event_of(m)); });
    take_all<sg_msgs_msg_dds__Status_>(status, [&](const auto& m) { statuses.push_back(status_of(m)); });
    append(raw_graphs, RmwStyleEndpoint::take_serialized(graph_raw));
    append(raw_events, RmwStyleEndpoint::take_serialized(events_raw));
    append(raw_statuses, RmwStyleEndpoint::take_serialized(status_raw));
    append(raw_diags, RmwStyleEndpoint::take_serialized(diag_raw));
  };
  std::vector<std::int64_t> stamps;
  for (const auto& f : frames) stamps.push_back(f.t_ns);
  paced(stamps, [&](std::size_t i) {
    PoseArrayFill fill(frames[i], i + 1);
    ASSERT_EQ(dds_write(poses, &fill.msg), DDS_RETCODE_OK);
  }, drain);
  // Until the graph is state 1, an event has come, and a status (and a
  // diagnostics array, sgd writes both once a second) that counted all 100 frames.
  const bool ready = eventually([&] {
    drain();
    return !graphs.empty() && graphs.back().facts == kTest1.front() && !raw_graphs.empty() && !raw_events.empty() &&
           !statuses.empty() && statuses.back().source && statuses.back().source->frames_ == frames.size() &&
           !raw_statuses.empty() && !raw_diags.empty();
  }, 20s);
  ASSERT_TRUE(ready) << "graphs " << graphs.size() << ", events " << raw_events.size() << ", statuses "
                     << raw_statuses.size() << ", diagnostics " << raw_diags.size() << "\nsgd said:\n" << sgd.process().err();

  // One of each to files, decoded in one run of the script. The
  // diagnostics topic is the domain's (other sgds may write there): all of
  // them, ours picked by content.
  std::string args = shell_quoted(kIdl);
  auto add = [&](const char* type, const std::string& name, const Bytes& b) {
    write_file(dir / name, b);
    args += std::string(" ") + type + ":" + shell_quoted(dir / name);
  };
  add("sg_msgs/SceneGraph", "graph.cdr", raw_graphs.back());
  add("sg_msgs/SceneGraphEvent", "event.cdr", raw_events.front());
  add("sg_msgs/Status", "status.cdr", raw_statuses.back());
  for (std::size_t i = 0; i < raw_diags.size() && i < 16; ++i) {
    add("diagnostic_msgs/DiagnosticArray", "diagnostics_" + std::to_string(i) + ".cdr", raw_diags[i]);
  }
  const ProcessResult decoded = run(node_script("decode " + args));
  ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
  if (std::getenv("SG_ROS2_DUMP") != nullptr) std::cerr << decoded.out;  // to see what Foxglove made of them
  std::vector<nlohmann::json> out;
  std::istringstream lines(decoded.out);
  for (std::string line; std::getline(lines, line);) out.push_back(nlohmann::json::parse(line));
  ASSERT_GE(out.size(), 4u) << decoded.out;
  for (const auto& j : out) {
    // Cyclone pads a sample to a multiple of 4 bytes; nothing else is left over.
    EXPECT_LE(j["bytes"].get<int>() - j["bytes_read"].get<int>(), 3) << j.dump();
  }

  // The graph: as the typed sample with its event number says, state 1.
  const nlohmann::json& jg = out[0]["message"];
  const auto typed_graph = std::find_if(graphs.begin(), graphs.end(), [&](const GraphSample& s) {
    return std::to_string(s.event_number) == jg["event_number"].get<std::string>();
  });
  ASSERT_NE(typed_graph, graphs.end()) << jg.dump();
  EXPECT_EQ(facts_of_json(jg["triplets"]), kTest1.front());
  EXPECT_EQ(facts_of_json(jg["triplets"]), typed_graph->facts);
  EXPECT_EQ(jg["run_id"].get<std::string>(), std::to_string(typed_graph->run_id));
  EXPECT_NE(jg["run_id"].get<std::string>(), "0");
  EXPECT_EQ(jg["cycle"].get<std::string>(), std::to_string(typed_graph->cycle));
  EXPECT_EQ(ns_of_json(jg["header"]["stamp"]), typed_graph->stamp_ns);
  EXPECT_EQ(jg["header"]["frame_id"], "world");

  // The first event: number 1, what the first frame added.
  const nlohmann::json& je = out[1]["message"];
  const auto typed_event = std::find_if(evs.begin(), evs.end(), [&](const EventSample& s) {
    return std::to_string(s.event_number) == je["event_number"].get<std::string>();
  });
  ASSERT_NE(typed_event, evs.end()) << je.dump();
  EXPECT_EQ(je["event_number"], "1");
  EXPECT_EQ(je["run_id"].get<std::string>(), jg["run_id"].get<std::string>());
  EXPECT_EQ(facts_of_json(je["added"]), typed_event->added);
  EXPECT_EQ(facts_of_json(je["removed"]), typed_event->removed);
  EXPECT_FALSE(typed_event->added.empty());
  EXPECT_EQ(ns_of_json(je["header"]["stamp"]), typed_event->stamp_ns);
  EXPECT_GE(ns_of_json(je["header"]["stamp"]), frames.front().t_ns);
  EXPECT_LE(ns_of_json(je["header"]["stamp"]), frames.back().t_ns);
  EXPECT_EQ(je["cycle"].get<std::string>(), std::to_string(typed_event->cycle));

  // The status: this sgd, this run, our source.
  const nlohmann::json& js = out[2]["message"];
  const auto typed_status = std::find_if(statuses.begin(), statuses.end(), [&](const StatusSample& s) {
    return s.stamp_ns == ns_of_json(js["header"]["stamp"]);
  });
  ASSERT_NE(typed_status, statuses.end()) << js.dump();
  EXPECT_EQ(js["run_id"].get<std::string>(), jg["run_id"].get<std::string>());
  EXPECT_EQ(js["pid"].get<int>(), sgd.pid());
  EXPECT_EQ(js["host"].get<std::string>(), typed_status->host);
  EXPECT_EQ(js["header"]["frame_id"], "");
  EXPECT_EQ(js["cycles"].get<std::string>(), std::to_string(typed_status->cycles));
  EXPECT_EQ(js["frames_received"].get<std::string>(), std::to_string(typed_status->frames_received));
  bool ours = false;
  for (const auto& s : js["sources"]) {
    if (s["name"] != kSource) continue;
    ours = true;
    EXPECT_EQ(s["last_sequence_number"].get<std::string>(), std::to_string(typed_status->source->last_sequence_number_));
    EXPECT_EQ(ns_of_json(s["last_stamp"]), ns_of(typed_status->source->last_stamp_));
    EXPECT_EQ(s["age_s"].get<double>(), typed_status->source->age_s_);
  }
  EXPECT_TRUE(ours) << js.dump();
  EXPECT_TRUE(js["stale_objects"].is_array());

  // The diagnostics: sgd's array names its cell (or its pid) somewhere.
  std::optional<nlohmann::json> diag;
  std::string all_diags;
  for (std::size_t i = 3; i < out.size(); ++i) {
    const std::string text = out[i]["message"].dump();
    all_diags += text + "\n";
    if (text.find(sgd.cell()) != std::string::npos) diag = out[i]["message"];
  }
  ASSERT_TRUE(diag.has_value()) << "no DiagnosticArray names cell " << sgd.cell() << ":\n" << all_diags;
  ASSERT_FALSE((*diag)["status"].empty());
  for (const auto& s : (*diag)["status"]) {
    EXPECT_LE(s["level"].get<int>(), 3) << s.dump();
    EXPECT_FALSE(s["name"].get<std::string>().empty());
    for (const auto& kv : s["values"]) EXPECT_TRUE(kv.contains("key") && kv.contains("value"));
  }
  EXPECT_GT(ns_of_json((*diag)["header"]["stamp"]), 0);
  bool pid_named = false;  // and it is this sgd's (its pid among the values)
  for (const auto& s : (*diag)["status"]) {
    for (const auto& kv : s["values"]) pid_named |= kv["key"] == "pid" && kv["value"] == std::to_string(sgd.pid());
  }
  EXPECT_TRUE(pid_named) << diag->dump();
  sgd.stop();
}

// (1b) The actions topic (/sg/<cell>/actions) that `sg segment --cell`
// writes as it cuts the live graph: an rmw-style node, whose poses drive the
// stacking scene through sgd, reads the two pick-and-place actions (also as
// a late joiner: transient-local), and Foxglove's reader decodes them from
// the shipped Action.msg as the typed samples say.
struct ActionSample {
  std::uint64_t run_id = 0, number = 0;
  std::int64_t start_ns = 0, end_ns = 0, stamp_ns = 0;
  std::string frame_id, gripper, held;
  std::vector<std::string> objects;
  Graph added, deleted, before, after;
};
ActionSample action_of(const sg_msgs_msg_dds__Action_& m) {
  ActionSample a;
  a.run_id = m.run_id_;
  a.number = m.number_;
  a.start_ns = ns_of(m.start_);
  a.end_ns = ns_of(m.end_);
  a.stamp_ns = ns_of(m.header_.stamp_);
  a.frame_id = m.header_.frame_id_;
  a.gripper = m.gripper_;
  a.held = m.held_;
  for (std::uint32_t i = 0; i < m.objects_._length; ++i) a.objects.emplace_back(m.objects_._buffer[i]);
  a.added = facts_of(m.added_);
  a.deleted = facts_of(m.deleted_);
  a.before = facts_of(m.before_);
  a.after = facts_of(m.after_);
  return a;
}

TEST(Ros2Wire, ANodeReadsTheLiveActionsAndFoxgloveDecodesThem) {
  require_node();
  if (HasFatalFailure()) return;
  TempDir dir;
  std::vector<io::LogFrame> frames = stacking_frames(dir);
  ASSERT_FALSE(frames.empty());
  Sgd sgd("actions");
  Background segment(bin("sg") + " segment --cell " + sgd.cell() + " --dds-config " + shell_quoted(kDds) +
                     " --format json --timeout 30");
  RmwStyleEndpoint ep(kDds);
  CellTopics topics(ep, sgd.cell());
  const dds_entity_t actions_topic = ep.topic(ros_topic(sgd.cell(), "actions"), sg_msgs_msg_dds__Action__desc);
  const QosProfile kActionsQos = QosProfile::latched(16);
  const dds_entity_t poses = ep.writer(topics.poses, kPosesQos);
  const dds_entity_t actions = ep.reader(actions_topic, kActionsQos), actions_raw = ep.reader(actions_topic, kActionsQos);
  const dds_entity_t graph = ep.reader(topics.graph, kGraphQos);
  expect_matched({{"poses writer", poses}}, {{"actions reader", actions}, {"actions raw reader", actions_raw}, {"graph reader", graph}}, sgd);
  if (HasFatalFailure()) return;
  // sg segment follows sgd's graph before the first pose.
  ASSERT_TRUE(eventually([&] { return segment.err().find("following cell") != std::string::npos; }, 20s)) << segment.err();

  std::vector<ActionSample> typed;
  std::vector<Bytes> raw;
  auto drain = [&] {
    take_all<sg_msgs_msg_dds__Action_>(actions, [&](const auto& m) { typed.push_back(action_of(m)); });
    for (Bytes& b : RmwStyleEndpoint::take_serialized(actions_raw)) raw.push_back(std::move(b));
  };
  std::vector<std::int64_t> stamps;
  for (const auto& f : frames) stamps.push_back(f.t_ns);
  paced(stamps, [&](std::size_t i) {
    PoseArrayFill fill(frames[i], i + 1);
    ASSERT_EQ(dds_write(poses, &fill.msg), DDS_RETCODE_OK);
  }, drain);
  ASSERT_TRUE(eventually([&] { drain(); return typed.size() >= 2 && raw.size() >= 2; }, 20s))
      << typed.size() << " actions\nsg segment said:\n" << segment.err() << "\nsgd said:\n" << sgd.process().err();
  std::this_thread::sleep_for(1s);  // the scene's last second: no third action comes
  drain();
  ASSERT_EQ(typed.size(), 2u);

  // The thesis's test 1: cube_1 onto cube_2, then cone_1 onto cube_1.
  const ActionSample& first = typed[0];
  const ActionSample& second = typed[1];
  EXPECT_NE(first.run_id, 0u);
  EXPECT_EQ(second.run_id, first.run_id);
  EXPECT_EQ(first.number, 1u);
  EXPECT_EQ(second.number, 2u);
  EXPECT_EQ(first.gripper, "gripper_1");
  EXPECT_EQ(first.held, "cube_1");
  EXPECT_EQ(second.held, "cone_1");
  EXPECT_EQ(first.objects, (std::vector<std::string>{"cube_1", "cube_2"}));
  EXPECT_EQ(first.added, (Graph{fact("cube_1", "on_top_of", "cube_2"), fact("cube_1", "stacked", "cube_1"),
                                fact("cube_2", "blocked", "cube_2")}));
  EXPECT_EQ(first.deleted, (Graph{fact("cube_2", "graspable", "cube_2")}));
  EXPECT_EQ(first.before, kTest1.front());
  EXPECT_EQ(second.before, first.after);
  EXPECT_EQ(second.after, kTest1.back());
  EXPECT_EQ(second.added.count(fact("cone_1", "on_top_of", "cube_1")), 1u);
  EXPECT_EQ(first.stamp_ns, first.end_ns);
  EXPECT_EQ(first.frame_id, "world");
  // Grasped at 5 s and let go at 12 s: an action's times are those of
  // sgd's cycles that took the frames, never earlier, and at most two of its
  // cycles later (a 10 ms cycle spans kSpeed x 10 ms of the scene's time).
  const double cycles_2 = 2 * 0.010 * kSpeed;
  EXPECT_GE(static_cast<double>(first.start_ns) * 1e-9, 5.0 - 1e-9);
  EXPECT_LE(static_cast<double>(first.start_ns) * 1e-9, 5.0 + cycles_2);
  EXPECT_GE(static_cast<double>(first.end_ns) * 1e-9, 12.0 - 1e-9);
  EXPECT_LE(static_cast<double>(first.end_ns) * 1e-9, 12.0 + cycles_2);
  EXPECT_LT(first.end_ns, second.start_ns);

  // What sg segment printed: the same two, as JSON lines.
  std::vector<nlohmann::json> printed;
  std::istringstream lines(segment.out());
  for (std::string line; std::getline(lines, line);) printed.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(printed.size(), 2u) << segment.out();
  EXPECT_EQ(printed[1]["number"], 2);
  EXPECT_EQ(printed[1]["held"], "cone_1");

  // Foxglove decodes both from Action.msg, field for field.
  std::string args = shell_quoted(kIdl);
  for (std::size_t i = 0; i < 2; ++i) {
    const std::filesystem::path file = dir / ("action_" + std::to_string(i) + ".cdr");
    write_file(file, raw[i]);
    args += " sg_msgs/Action:" + shell_quoted(file);
  }
  const ProcessResult decoded = run(node_script("decode " + args));
  ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
  std::istringstream out(decoded.out);
  std::size_t i = 0;
  for (std::string line; std::getline(out, line); ++i) {
    ASSERT_LT(i, 2u);
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_LE(j["bytes"].get<int>() - j["bytes_read"].get<int>(), 3) << line;
    const nlohmann::json& m = j["message"];
    const ActionSample& a = typed[i];
    EXPECT_EQ(m["number"].get<std::string>(), std::to_string(a.number));
    EXPECT_EQ(m["run_id"].get<std::string>(), std::to_string(a.run_id));
    EXPECT_EQ(ns_of_json(m["start"]), a.start_ns);
    EXPECT_EQ(ns_of_json(m["end"]), a.end_ns);
    EXPECT_EQ(ns_of_json(m["header"]["stamp"]), a.stamp_ns);
    EXPECT_EQ(m["gripper"], a.gripper);
    EXPECT_EQ(m["held"], a.held);
    EXPECT_EQ(m["objects"].get<std::vector<std::string>>(), a.objects);
    EXPECT_EQ(facts_of_json(m["added"]), a.added);
    EXPECT_EQ(facts_of_json(m["deleted"]), a.deleted);
    EXPECT_EQ(facts_of_json(m["before"]), a.before);
    EXPECT_EQ(facts_of_json(m["after"]), a.after);
  }
  EXPECT_EQ(i, 2u);

  // The writer as a ROS 2 node sees it; and a node that joins now gets both.
  const std::vector<Peer> writers = peers(actions, false);
  ASSERT_EQ(writers.size(), 1u);
  EXPECT_EQ(writers[0].topic, "rt/sg/" + sgd.cell() + "/actions");
  EXPECT_EQ(writers[0].type, "sg_msgs::msg::dds_::Action_");
  EXPECT_EQ(writers[0].durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  EXPECT_EQ(writers[0].representations, std::vector<dds_data_representation_id_t>{DDS_DATA_REPRESENTATION_XCDR1});
  RmwStyleEndpoint late(kDds);
  const dds_entity_t late_actions =
      late.reader(late.topic(ros_topic(sgd.cell(), "actions"), sg_msgs_msg_dds__Action__desc), kActionsQos);
  std::vector<ActionSample> late_typed;
  ASSERT_TRUE(eventually([&] {
    take_all<sg_msgs_msg_dds__Action_>(late_actions, [&](const auto& m) { late_typed.push_back(action_of(m)); });
    return late_typed.size() >= 2;
  }, 15s));
  EXPECT_EQ(late_typed[1].number, 2u);

  segment.signal(SIGINT);
  EXPECT_EQ(segment.wait_exit(5s), 0) << segment.err();
  EXPECT_NE(segment.err().find("2 actions published on rt/sg/" + sgd.cell() + "/actions"), std::string::npos)
      << segment.err();
  sgd.stop();
}

// (2b) Poses serialised by Foxglove's ROS 2 writer, written as they are
// (rmw_publish_serialized_message's way), drive sgd to state 7.
TEST(Ros2Wire, FoxgloveEncodedPosesDriveSgd) {
  require_node();
  if (HasFatalFailure()) return;
  TempDir dir;
  const std::vector<io::LogFrame> frames = stacking_frames(dir);
  ASSERT_FALSE(frames.empty());
  const ProcessResult encoded = run(node_script("encode " + shell_quoted(kIdl) + " " + shell_quoted(dir / "poses.jsonl") +
                                                " " + shell_quoted(dir / "frames.bin") + " " + kSource));
  ASSERT_EQ(encoded.exit_code, 0) << encoded.err;
  std::vector<Bytes> messages;
  {
    std::ifstream in(dir / "frames.bin", std::ios::binary);
    std::uint32_t len = 0;
    while (in.read(reinterpret_cast<char*>(&len), 4)) {
      Bytes b(len);
      in.read(reinterpret_cast<char*>(b.data()), len);
      messages.push_back(std::move(b));
    }
  }
  ASSERT_EQ(messages.size(), frames.size()) << encoded.out;
  std::vector<std::int64_t> stamps;
  for (const Bytes& b : messages) {
    ASSERT_GE(b.size(), 12u);
    EXPECT_EQ(b[1], 0x01) << "Foxglove writes CDR_LE";
    std::int32_t sec = 0;
    std::uint32_t nanosec = 0;
    std::memcpy(&sec, &b[4], 4);
    std::memcpy(&nanosec, &b[8], 4);
    stamps.push_back(std::int64_t{sec} * 1000000000 + nanosec);
  }
  EXPECT_EQ(stamps.back(), frames.back().t_ns);

  Sgd sgd("foxglove_poses");
  RmwStyleEndpoint ep(kDds);
  CellTopics topics(ep, sgd.cell());
  const dds_entity_t poses = ep.writer(topics.poses, kPosesQos);
  const dds_entity_t graph = ep.reader(topics.graph, kGraphQos);
  const dds_entity_t status = ep.reader(topics.status, kStatusQos);
  expect_matched({{"poses writer", poses}}, {{"scene_graph reader", graph}, {"status reader", status}}, sgd);
  if (HasFatalFailure()) return;
  std::optional<GraphSample> last;
  std::optional<StatusSample> st;
  auto drain = [&] {
    take_all<sg_msgs_msg_dds__SceneGraph_>(graph, [&](const auto& m) { last = graph_of(m); });
    take_all<sg_msgs_msg_dds__Status_>(status, [&](const auto& m) { st = status_of(m); });
  };
  paced(stamps, [&](std::size_t i) { RmwStyleEndpoint::write_serialized(poses, messages[i]); }, drain);
  const std::uint64_t n = messages.size();
  const bool done = eventually([&] {
    drain();
    return last && last->facts == kTest1.back() && st && st->source && st->source->frames_ == n;
  }, 30s);
  ASSERT_TRUE(done) << "last graph:\n" << (last ? show(last->facts) : std::string("(none)")) << "\nsgd said:\n"
                    << sgd.process().err();
  EXPECT_GT(last->stamp_ns, frames.front().t_ns);
  EXPECT_LE(last->stamp_ns, frames.back().t_ns);
  EXPECT_EQ(st->input_errors, 0u);
  EXPECT_EQ(st->source->frames_lost_, 0u);
  EXPECT_EQ(st->source->frames_refused_, 0u);
  EXPECT_EQ(st->source->objects_refused_, 0u);
  EXPECT_EQ(st->source->last_sequence_number_, n);
  sgd.stop();
}

}  // namespace
}  // namespace sg::test

namespace sg::test {
namespace {

// (3) The check service as a ROS 2 client on rmw_cyclonedds calls it: the
// request written the way rmw_send_request() writes one (Foxglove's ROS 2
// writer serialises the Check_Request message from Check.srv; rmw's header,
// its client's writer instance handle and sequence number, goes before the
// fields), on rq/sg/<cell>/checkRequest with the client's clientid; the
// reply taken from rr/sg/<cell>/checkReply as rmw_take_response() takes it
// (the header first: only a reply with the client's guid is the client's,
// its sequence number says which request), and its fields decoded by
// Foxglove's ROS 2 reader from the Check_Response half of Check.srv.
struct ServiceCall {
  Bytes header;  // the 16 bytes after the encapsulation
  nlohmann::json reply;
};

Bytes with_request_header(const Bytes& message, std::uint64_t guid, std::int64_t seq) {
  // Serialization.cpp serialize_top_level(cdds_request_wrapper_t): the
  // encapsulation header, guid and seq as raw (little-endian host) bytes,
  // then the message's CDR (its alignment counted from after the
  // encapsulation, so 16 bytes in front shift nothing).
  Bytes out(message.begin(), message.begin() + 4);
  const auto* g = reinterpret_cast<const std::uint8_t*>(&guid);
  const auto* s = reinterpret_cast<const std::uint8_t*>(&seq);
  out.insert(out.end(), g, g + 8);
  out.insert(out.end(), s, s + 8);
  out.insert(out.end(), message.begin() + 4, message.end());
  return out;
}

TEST(Ros2Wire, AnRmwStyleClientCallsTheCheckServiceAndFoxgloveDecodesTheReply) {
  require_node();
  if (HasFatalFailure()) return;
  TempDir dir;
  std::vector<io::LogFrame> frames = stacking_frames(dir);
  ASSERT_GT(frames.size(), 100u);
  frames.resize(100);  // state 1: three graspable objects
  Sgd sgd("check_service");
  RmwStyleEndpoint ep(kDds);
  CellTopics topics(ep, sgd.cell());
  const auto [rq, rr] = ep.service_topics(ros_topic(sgd.cell(), "check"), sg_msgs_srv_dds__Check_Request__desc,
                                          sg_msgs_srv_dds__Check_Response__desc);
  EXPECT_STREQ(ep.descriptor_of(rq).m_typename, "sg_msgs::srv::dds_::Check_Request_");
  char name[256] = {0};
  ASSERT_GE(dds_get_name(rq, name, sizeof(name)), 0);
  EXPECT_EQ(std::string(name), "rq/sg/" + sgd.cell() + "/checkRequest");
  ASSERT_GE(dds_get_name(rr, name, sizeof(name)), 0);
  EXPECT_EQ(std::string(name), "rr/sg/" + sgd.cell() + "/checkReply");
  const std::string client_id = ep.client_user_data();
  const dds_entity_t request_writer = ep.writer(rq, QosProfile::services_default(client_id));
  const dds_entity_t reply_reader = ep.reader(rr, QosProfile::services_default(client_id));
  const dds_entity_t poses = ep.writer(topics.poses, kPosesQos);
  // rmw_service_server_is_available: the request writer and the reply
  // reader both matched.
  expect_matched({{"poses writer", poses}, {"check request writer", request_writer}},
                 {{"check reply reader", reply_reader}}, sgd);
  if (HasFatalFailure()) return;
  std::vector<std::int64_t> stamps;
  for (const auto& f : frames) stamps.push_back(f.t_ns);
  paced(stamps, [&](std::size_t i) {
    PoseArrayFill fill(frames[i], i + 1);
    ASSERT_EQ(dds_write(poses, &fill.msg), DDS_RETCODE_OK);
  }, [] {});

  dds_instance_handle_t guid = 0;  // rmw: header.guid = info->client.pub->pubiid
  ASSERT_EQ(dds_get_instance_handle(request_writer, &guid), DDS_RETCODE_OK);
  std::int64_t seq = 0;
  auto call = [&](const nlohmann::json& request) {
    const std::filesystem::path req_file = dir / "request.cdr";
    const ProcessResult enc = run(node_script("encode-message " + shell_quoted(kIdl) + " sg_msgs/Check_Request '" +
                                              request.dump() + "' " + shell_quoted(req_file)));
    EXPECT_EQ(enc.exit_code, 0) << enc.err;
    const std::string text = slurp(req_file);
    const Bytes message(text.begin(), text.end());
    ++seq;
    RmwStyleEndpoint::write_serialized(request_writer, with_request_header(message, guid, seq));
    std::optional<ServiceCall> out;
    const bool replied = eventually([&] {
      for (Bytes& b : RmwStyleEndpoint::take_serialized(reply_reader)) {
        if (b.size() < 20) continue;
        std::uint64_t g = 0;
        std::int64_t s = 0;
        std::memcpy(&g, b.data() + 4, 8);
        std::memcpy(&s, b.data() + 12, 8);
        if (g != guid || s != seq) continue;  // rmw_take_response's srcfilter, then the sequence number
        Bytes fields(b.begin(), b.begin() + 4);
        fields.insert(fields.end(), b.begin() + 20, b.end());
        write_file(dir / "reply.cdr", fields);
        const ProcessResult dec =
            run(node_script("decode " + shell_quoted(kIdl) + " sg_msgs/Check_Response:" + shell_quoted(dir / "reply.cdr")));
        EXPECT_EQ(dec.exit_code, 0) << dec.err;
        const nlohmann::json j = nlohmann::json::parse(dec.out);
        EXPECT_LE(j["bytes"].get<int>() - j["bytes_read"].get<int>(), 3) << j.dump();
        out = ServiceCall{Bytes(b.begin() + 4, b.begin() + 20), j["message"]};
      }
      return out.has_value();
    }, 10s);
    EXPECT_TRUE(replied) << "no reply to request " << seq << "; sgd said:\n" << sgd.process().err();
    return out;
  };

  std::optional<ServiceCall> r = call({{"condition", "graspable(?x), upright(?x)"}, {"action", ""}, {"args", nlohmann::json::array()},
                                       {"post", false}, {"event_number", "0n"}, {"max_bindings", 2}});
  ASSERT_TRUE(r.has_value());
  const nlohmann::json& m = r->reply;
  EXPECT_TRUE(m["understood"].get<bool>()) << m.dump();
  EXPECT_TRUE(m["holds"].get<bool>()) << m.dump();
  EXPECT_EQ(m["variables"], nlohmann::json::array({"x"}));
  EXPECT_EQ(m["binding_count"], "3");  // cube_1, cube_2, cone_1; two sent
  ASSERT_EQ(m["bindings"].size(), 2u) << m.dump();
  EXPECT_EQ(m["bindings"][0]["values"].size(), 1u);
  EXPECT_NE(m["event_number"], "0");
  EXPECT_EQ(m["event_number"], m["newest_event_number"]);
  EXPECT_NE(m["run_id"], "0");
  EXPECT_NE(m["explanation"].get<std::string>().find("holds, 3 bindings"), std::string::npos) << m.dump();

  r = call({{"condition", "holding(gripper_1, ?x:cube)"}, {"action", ""}, {"args", nlohmann::json::array()},
            {"post", false}, {"event_number", "0n"}, {"max_bindings", 0}});
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->reply["understood"].get<bool>());
  EXPECT_FALSE(r->reply["holds"].get<bool>());
  EXPECT_EQ(r->reply["binding_count"], "0");
  EXPECT_FALSE(r->reply["literals"].empty()) << r->reply.dump();

  r = call({{"condition", "graspable(?x"}, {"action", ""}, {"args", nlohmann::json::array()}, {"post", false},
            {"event_number", "0n"}, {"max_bindings", 0}});
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->reply["understood"].get<bool>());
  EXPECT_NE(r->reply["error"].get<std::string>().find("^"), std::string::npos) << r->reply.dump();
  sgd.stop();
}

}  // namespace
}  // namespace sg::test
