// The DDS edge of sg: Cyclone DDS participants, the topics of one cell as
// docs/DDS.md lists them with their QoS, waiting, and the conversions between
// sg's types and the sg_msgs samples. Used by sgd's I/O thread and the tools;
// never by a cycle thread (Cyclone may allocate and block).
//
// The topics are keyless, one set per cell, named and typed as a ROS 2 node
// on rmw_cyclonedds names and types them (ROS 2 topic /sg/<cell>/poses is
// DDS topic rt/sg/<cell>/poses of type sg_msgs::msg::dds_::PoseArray_): the
// types are written from the .msg files of idl/sg_msgs (idl/msg_to_dds_idl.py).
#pragma once

#include <dds/dds.h>

#include <array>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstring>
#include <span>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sg/dds/graph_stream.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "sg/expected.hpp"
#include "sg_msgs.h"

namespace sg::dds {

// The cell of the tools' --cell when not given: the thesis cell's name
// (config/thesis_cell.toml).
inline constexpr const char* kDefaultCell = "thesis_cell";
// The frame_id of every header sg writes: the cell's world frame.
inline constexpr const char* kWorldFrame = "world";
inline constexpr int kEventsDepth = 256;  // keep-last depth of the events topic
inline constexpr int kActionsDepth = 16;  // keep-last depth of the actions topic (transient-local)
// Keep-last depth of a reader of the poses topic: every source of the cell
// writes into this one history (the topic has no key), and sgd drains it
// whenever a sample arrives, so it only needs to hold what comes while the
// I/O thread is busy.
inline constexpr int kPosesDepth = 1024;
// At most this many triplets in one graph or one event (the bound of the
// message's sequence, as ROS 2 bindings take it).
inline constexpr std::uint32_t kMaxGraphTriplets = 65535;

// The services' request and reply topics (docs/DDS.md "Conditions and
// watches") are named and typed as rmw_cyclonedds names a ROS 2 service's:
// service /sg/<cell>/check is DDS topics rq/sg/<cell>/checkRequest (type
// sg_msgs::srv::dds_::Check_Request_) and rr/sg/<cell>/checkReply
// (Check_Response_).
enum class Topic {
  kPoses,
  kSceneGraph,
  kEvents,
  kStatus,
  kDiagnostics,
  kConditions,
  kCheckRequest,
  kCheckReply,
  kWatchRequest,
  kWatchReply,
  kActions,
  kCount
};

// "rt/sg/<cell>/poses", ...; "rt/diagnostics" (ROS 2's /diagnostics, shared by
// every node of the domain) for kDiagnostics; "rq/sg/<cell>/checkRequest",
// "rr/sg/<cell>/checkReply", ... for the services.
std::string topic_name(Topic t, std::string_view cell);
// The ROS 2 name of the same topic: "/sg/<cell>/poses"; of a service's
// request or reply topic, the service's: "/sg/<cell>/check".
std::string ros_topic_name(Topic t, std::string_view cell);

// Owns a participant and the topics of one cell. Move-only.
class Participant {
 public:
  // `config`: a Cyclone XML file (e.g. config/dds/loopback.xml); nullopt uses
  // CYCLONEDDS_URI or Cyclone's defaults. `cell`: whose topics it reads
  // and writes (a name check_cell_name() accepts). On failure, `bad_config`
  // (if given) tells whether the config was at fault (a file that is not
  // there or that Cyclone refuses: a tool exits 2) or DDS itself (1).
  static Expected<Participant> create(const std::optional<std::filesystem::path>& config, std::string_view cell,
                                      bool* bad_config = nullptr);
  Participant(Participant&& other) noexcept;
  Participant& operator=(Participant&&) = delete;
  Participant(const Participant&) = delete;
  ~Participant();

  [[nodiscard]] dds_entity_t handle() const noexcept { return participant_; }
  [[nodiscard]] const std::string& cell() const noexcept { return cell_; }

  // Readers and writers with the QoS of their topic. Writers write XCDR1
  // (what rmw_cyclonedds reads); readers take XCDR1 and XCDR2.
  Expected<dds_entity_t> reader(Topic t) const;
  Expected<dds_entity_t> writer(Topic t) const;

  // The same with another history: keep-last `history_depth`, or keep-all
  // for kKeepAll. History is not a requested/offered policy, so these still
  // match every peer of the topic. The recorder keeps all (it may miss no
  // frame); the pose sources keep enough unacknowledged samples to
  // retransmit them to a reader that matched a little after the writer did.
  static constexpr std::int32_t kKeepAll = 0;
  Expected<dds_entity_t> reader(Topic t, std::int32_t history_depth) const;
  Expected<dds_entity_t> writer(Topic t, std::int32_t history_depth) const;
  // The same with USER_DATA `user_data` (a service client's
  // "clientid=...;", service.hpp).
  Expected<dds_entity_t> reader(Topic t, std::int32_t history_depth, std::string_view user_data) const;
  Expected<dds_entity_t> writer(Topic t, std::int32_t history_depth, std::string_view user_data) const;

  // The cells whose scene graph some participant of the domain writes now
  // (from DDS's built-in publication topic), sorted: what a tool that heard
  // nothing of its own cell tells its user. Waits up to `wait` for
  // discovery.
  [[nodiscard]] std::vector<std::string> cells_seen(std::chrono::milliseconds wait) const;

 private:
  Participant() = default;
  // The topic, made on first use (negative: Cyclone's error).
  dds_entity_t topic_of(Topic t) const;
  Expected<dds_entity_t> endpoint(bool writer, Topic t, std::optional<std::int32_t> history_depth,
                                  std::string_view user_data = {}) const;
  dds_entity_t domain_ = 0;
  dds_entity_t participant_ = 0;
  std::string cell_;
  mutable std::array<dds_entity_t, static_cast<std::size_t>(Topic::kCount)> topics_{};
};

// "" when the process can read the Cyclone config that CYCLONEDDS_URI names
// (or there is none), else why not ("CYCLONEDDS_URI names FILE: no such
// file"). Cyclone itself says only that it cannot create a domain.
std::string cyclonedds_uri_problem();

// Blocks until one of the readers has data, wake() is called, or the
// timeout passes.
class Waiter {
 public:
  Waiter(const Participant& p, std::initializer_list<dds_entity_t> readers);
  ~Waiter();
  Waiter(const Waiter&) = delete;
  Waiter& operator=(const Waiter&) = delete;
  void wait(std::chrono::microseconds timeout) const;
  // From any thread: the current or next wait() returns.
  void wake() const;

 private:
  dds_entity_t waitset_ = 0;
  dds_entity_t guard_ = 0;
  std::vector<dds_entity_t> conditions_;
};

// Whether the writer of publication handle `writer` (a sample's
// dds_sample_info_t::publication_handle) is still matched by `reader`: a
// run of sgd whose writer is gone is over.
bool publication_matched(dds_entity_t reader, dds_instance_handle_t writer);

// Waits until `writer` is matched by at least one reader, up to `timeout`.
bool wait_for_reader(dds_entity_t writer, std::chrono::milliseconds timeout);

// Takes every available sample of type T from `reader` and calls `fn` on each
// valid one (loaned: no copy) with the sample's info.
template <typename T>
void take_each(dds_entity_t reader, const std::function<void(const T&, const dds_sample_info_t&)>& fn) {
  constexpr int kBatch = 16;
  void* samples[kBatch] = {nullptr};
  dds_sample_info_t infos[kBatch];
  while (true) {
    const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) fn(*static_cast<const T*>(samples[i]), infos[i]);
    }
    dds_return_loan(reader, samples, n);
  }
}
template <typename T>
void take_each(dds_entity_t reader, const std::function<void(const T&)>& fn) {
  take_each<T>(reader, std::function<void(const T&, const dds_sample_info_t&)>(
                           [&fn](const T& sample, const dds_sample_info_t&) { fn(sample); }));
}

// Copies a bounded string into a char[N] with truncation and NUL.
template <std::size_t N>
void copy_string(char (&out)[N], std::string_view s) {
  const std::size_t n = std::min(s.size(), N - 1);
  std::memcpy(out, s.data(), n);
  out[n] = '\0';
}

// An unbounded string field of a received sample ("" for a null pointer,
// which Cyclone never gives but a hand-made sample may).
inline std::string_view text_of(const char* s) noexcept { return s == nullptr ? std::string_view() : s; }

// Stamps are ROS 2's builtin_interfaces/Time, int32 seconds and uint32
// nanoseconds in [0, 1e9) (-0.5 s is {-1, 500000000}), converted here and
// nowhere else. It holds -2147483648 to 2147483647.999999999 s: Unix epoch
// times from 1901-12-13 to 2038-01-19.
inline constexpr std::int64_t kStampMinNs = std::int64_t{INT32_MIN} * io::kNsPerSecond;
inline constexpr std::int64_t kStampMaxNs = std::int64_t{INT32_MAX} * io::kNsPerSecond + (io::kNsPerSecond - 1);

// "" when t_ns fits a stamp, else why not (a sentence naming the range).
std::string stamp_range_problem(std::int64_t t_ns);
// t_ns as a stamp; false (and `out` untouched) when it does not fit.
bool to_stamp(std::int64_t t_ns, builtin_interfaces_msg_dds__Time_& out) noexcept;
// The same, clamped to the range (for times sg makes itself).
builtin_interfaces_msg_dds__Time_ clamped_stamp(std::int64_t t_ns) noexcept;
// A received stamp in nanoseconds. A nanosec of 1e9 or more (from a source
// that does not normalise) is added as it is, as ROS 2's rclcpp::Time takes
// it; any stamp fits an int64.
std::int64_t from_stamp(const builtin_interfaces_msg_dds__Time_& stamp) noexcept;
// The system clock now, in nanoseconds since the Unix epoch.
std::int64_t wall_clock_ns() noexcept;
// A run id, new at every start of a writer of numbered samples (sgd's
// graph stream, sg segment's actions): random, never 0.
std::uint64_t new_run_id();

// A PoseArray_ whose storage this object owns (no allocation per write
// once sized).
class PoseArrayMessage {
 public:
  // Fails, leaving the sample as it was, when the frame's time does not
  // fit the stamp (stamp_range_problem()).
  [[nodiscard]] Expected<Ok> fill(std::string_view source, std::uint64_t sequence_number, const io::LogFrame& frame);
  [[nodiscard]] const sg_msgs_msg_dds__PoseArray_& sample() const noexcept { return sample_; }

 private:
  std::string source_;
  std::vector<std::string> strings_;  // ids and types of the objects, then the removed ids
  std::vector<sg_msgs_msg_dds__ObjectPose_> objects_;
  std::vector<char*> removed_;
  sg_msgs_msg_dds__PoseArray_ sample_{};
};

// A received PoseArray_ as a frame (t_ns = its stamp, from_stamp()), with
// its objects and removals as they came.
io::LogFrame to_frame(const sg_msgs_msg_dds__PoseArray_& msg);

// Triplets of a message, and into one (the vector owns the storage the
// sequence points to).
std::vector<io::NamedTriplet> to_triplets(const dds_sequence_sg_msgs_msg_dds__Triplet_& seq);
void fill_triplets(std::span<const io::NamedTriplet> list, std::vector<sg_msgs_msg_dds__Triplet_>& storage,
                   dds_sequence_sg_msgs_msg_dds__Triplet_& seq);

// The graph stream's messages (graph_stream.hpp) from samples, and into
// samples whose storage the message object owns.
GraphSnapshot to_snapshot(const sg_msgs_msg_dds__SceneGraph_& msg);
GraphEvent to_event(const sg_msgs_msg_dds__SceneGraphEvent_& msg);
class SceneGraphMessage {
 public:
  // At most kMaxGraphTriplets triplets (the caller's to ensure).
  const sg_msgs_msg_dds__SceneGraph_& fill(const GraphSnapshot& s);

 private:
  std::vector<sg_msgs_msg_dds__Triplet_> storage_;
  sg_msgs_msg_dds__SceneGraph_ sample_{};
};
class SceneGraphEventMessage {
 public:
  const sg_msgs_msg_dds__SceneGraphEvent_& fill(const GraphEvent& e);

 private:
  std::vector<sg_msgs_msg_dds__Triplet_> added_, removed_;
  sg_msgs_msg_dds__SceneGraphEvent_ sample_{};
};

// A header: the stamp (clamped_stamp()) and kWorldFrame, or an empty
// frame_id when `world` is false.
std_msgs_msg_dds__Header_ header(std::int64_t t_ns, bool world = true) noexcept;

}  // namespace sg::dds
