// The DDS edge of sg: Cyclone DDS participants, the four topics of
// docs/ARCHITECTURE.md with their QoS, waiting, and the conversions between sg's
// types and the sg_msgs samples. Used by sgd's I/O thread and the tools;
// never by a cycle thread (Cyclone may allocate and block).
#pragma once

#include <dds/dds.h>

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

#include "sg/io/graph_format.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "sg/expected.hpp"
#include "sg_msgs.h"

namespace sg::dds {

// ROS 2 names (rmw_cyclonedds prefixes topics with "rt/").
inline constexpr const char* kPosesTopic = "rt/sg/poses";
inline constexpr const char* kSceneGraphTopic = "rt/sg/scene_graph";
inline constexpr const char* kEventsTopic = "rt/sg/scene_graph_events";
inline constexpr const char* kStatusTopic = "rt/sg/status";
inline constexpr int kEventsDepth = 256;  // keep-last depth of the events topic
// The cell of the tools' --cell when not given: the thesis cell's name
// (config/thesis_cell.toml).
inline constexpr const char* kDefaultCell = "thesis_cell";

enum class Topic { kPoses, kSceneGraph, kEvents, kStatus };

// Owns a participant and the four topics. Move-only.
class Participant {
 public:
  // `config`: a Cyclone XML file (e.g. config/dds/loopback.xml); nullopt uses
  // CYCLONEDDS_URI or Cyclone's defaults.
  static Expected<Participant> create(const std::optional<std::filesystem::path>& config);
  Participant(Participant&& other) noexcept;
  Participant& operator=(Participant&&) = delete;
  Participant(const Participant&) = delete;
  ~Participant();

  [[nodiscard]] dds_entity_t handle() const noexcept { return participant_; }

  // Readers and writers with the QoS of their topic.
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

 private:
  Participant() = default;
  // The topic, made on first use (negative: Cyclone's error).
  dds_entity_t topic_of(Topic t) const;
  Expected<dds_entity_t> endpoint(bool writer, Topic t, std::optional<std::int32_t> history_depth) const;
  dds_entity_t domain_ = 0;
  dds_entity_t participant_ = 0;
  mutable dds_entity_t topics_[4] = {0, 0, 0, 0};
};

// Blocks until one of the readers has data or the timeout passes.
class Waiter {
 public:
  Waiter(const Participant& p, std::initializer_list<dds_entity_t> readers);
  ~Waiter();
  Waiter(const Waiter&) = delete;
  Waiter& operator=(const Waiter&) = delete;
  void wait(std::chrono::microseconds timeout) const;

 private:
  dds_entity_t waitset_ = 0;
  std::vector<dds_entity_t> conditions_;
};

// Waits until `writer` is matched by at least one reader, up to `timeout`.
bool wait_for_reader(dds_entity_t writer, std::chrono::milliseconds timeout);

// Takes every available sample of type T from `reader` and calls `fn` on each
// valid one (loaned: no copy).
template <typename T>
void take_each(dds_entity_t reader, const std::function<void(const T&)>& fn) {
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

// Copies a bounded string into a char[N] with truncation and NUL.
template <std::size_t N>
void copy_string(char (&out)[N], std::string_view s) {
  const std::size_t n = std::min(s.size(), N - 1);
  std::memcpy(out, s.data(), n);
  out[n] = '\0';
}

// The pose message's stamp: ROS 2's builtin_interfaces/Time, int32 seconds
// and uint32 nanoseconds in [0, 1e9) (-0.5 s is {-1, 500000000}), converted
// here and nowhere else. It holds -2147483648 to 2147483647.999999999 s:
// Unix epoch times from 1901-12-13 to 2038-01-19.
inline constexpr std::int64_t kStampMinNs = std::int64_t{INT32_MIN} * io::kNsPerSecond;
inline constexpr std::int64_t kStampMaxNs = std::int64_t{INT32_MAX} * io::kNsPerSecond + (io::kNsPerSecond - 1);

// "" when t_ns fits a stamp, else why not (a sentence naming the range).
std::string stamp_range_problem(std::int64_t t_ns);
// t_ns as a stamp; false (and `out` untouched) when it does not fit.
bool to_stamp(std::int64_t t_ns, builtin_interfaces_msg_dds__Time_& out) noexcept;
// A received stamp in nanoseconds. A nanosec of 1e9 or more (from a source
// that does not normalise) is added as it is, as ROS 2's rclcpp::Time takes
// it; any stamp fits an int64.
std::int64_t from_stamp(const builtin_interfaces_msg_dds__Time_& stamp) noexcept;

// The graph topics' stamps (SceneGraph_, SceneGraphEvent_) stay doubles of
// seconds. An epoch time as a double is within 2.4e-7 s of itself, so the
// way back rounds to the microsecond: a pose time given to the microsecond
// comes back exact.
double graph_stamp(std::int64_t t_ns) noexcept;
std::int64_t graph_stamp_ns(double stamp) noexcept;

// A PoseArray_ whose storage this object owns (no allocation per write
// once sized).
class PoseArrayMessage {
 public:
  // Fails, leaving the sample as it was, when the frame's time does not
  // fit the stamp (stamp_range_problem()).
  [[nodiscard]] Expected<Ok> fill(std::string_view cell, std::uint64_t sequence_number, const io::LogFrame& frame);
  [[nodiscard]] const sg_msgs_msg_dds__PoseArray_& sample() const noexcept { return sample_; }

 private:
  std::vector<sg_msgs_msg_dds__ObjectPose_> objects_;
  sg_msgs_msg_dds__PoseArray_ sample_{};
};

// A received PoseArray_ as a frame (t_ns = its stamp, from_stamp()).
io::LogFrame to_frame(const sg_msgs_msg_dds__PoseArray_& msg);

// Triplets of a message, and into one (the vector owns the storage the
// sequence points to).
std::vector<io::NamedTriplet> to_triplets(const dds_sequence_sg_msgs_msg_dds__Triplet_& seq);
void fill_triplets(std::span<const io::NamedTriplet> list, std::vector<sg_msgs_msg_dds__Triplet_>& storage,
                   dds_sequence_sg_msgs_msg_dds__Triplet_& seq);

}  // namespace sg::dds
