// Recordings of a cell (docs/MCAP.md): the topics `sg record --format mcap`
// writes to an MCAP file as ROS 2 would (CDR as it came off the wire, the
// ROS 2 message definitions as schemas), and the way every tool that reads
// a pose log reads a recording, JSON Lines or MCAP alike.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sg/dds/dds_edge.hpp"
#include "sg/expected.hpp"
#include "sg/io/pose_log.hpp"

namespace sg::dds {

// A topic of a recording: the topic, its ROS 2 type and its QoS as the
// offered_qos_profiles of rosbag2 (the ros2 profile's channel metadata).
struct RecordedTopic {
  Topic topic;
  const char* ros_type;  // "sg_msgs/msg/PoseArray"
  bool transient_local;
  std::int32_t depth;
};
// poses, scene_graph, scene_graph_events, conditions, status, actions.
std::span<const RecordedTopic> recorded_topics();

// The full ROS 2 message definition of an sg_msgs type ("ros2msg": its .msg
// text, then each type it uses after a line of 80 '=' and "MSG: pkg/Name"),
// "" for a type that is not one of them.
std::string_view message_definition(std::string_view ros_type);

// offered_qos_profiles as rosbag2 writes it (YAML, a list of one profile).
std::string offered_qos_profiles(const RecordedTopic& t);

// The stamp of the std_msgs/Header that begins a serialized message (4-byte
// encapsulation header, then CDR): nullopt when the bytes are too short or
// not plain CDR (XCDR1 or XCDR2, either byte order).
std::optional<std::int64_t> header_stamp_ns(std::span<const std::uint8_t> serialized);

// A serialized sg_msgs/msg/PoseArray (encapsulation header, then CDR) as a
// frame, read by Cyclone's own CDR code with the type's generated ops, as
// sgd's reader takes it off the wire (validated and byte-swapped, then
// read). `source` and `sequence_number` (if given) get those fields. Fails
// with a sentence when Cyclone refuses the bytes.
Expected<io::LogFrame> pose_frame_from_cdr(std::span<const std::uint8_t> serialized, std::string* source = nullptr,
                                           std::uint64_t* sequence_number = nullptr);

// Whether `file` begins with the MCAP magic.
bool is_mcap_file(const std::filesystem::path& file);

// Reads a recording's frames, in order, as io::read_pose_log() does: a pose
// log (JSON Lines), or an MCAP file's pose channel (the one channel of type
// sg_msgs/msg/PoseArray in CDR; its messages in file order, each frame's
// `line` its number on the channel, 1, 2, 3, ...). A frame whose t goes back
// is skipped, a message that cannot be decoded too (both are issues). An
// MCAP file cut short is read up to its last whole chunk, and `warnings`
// says so. Fails when the file cannot be read or is no valid recording.
Expected<std::vector<io::LogFrame>> read_recording(const std::filesystem::path& file,
                                                   std::vector<io::LogIssue>& issues,
                                                   std::vector<std::string>& warnings);

}  // namespace sg::dds
