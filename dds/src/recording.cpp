#include "sg/dds/recording.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <memory>

#include "sg/io/mcap.hpp"
#include "sg/io/time_text.hpp"
#include "sg_msgs_definitions.hpp"

namespace sg::dds {
namespace {

constexpr std::array<RecordedTopic, 6> kRecordedTopics = {{
    {Topic::kPoses, "sg_msgs/msg/PoseArray", false, kPosesDepth},
    {Topic::kSceneGraph, "sg_msgs/msg/SceneGraph", true, 1},
    {Topic::kEvents, "sg_msgs/msg/SceneGraphEvent", false, kEventsDepth},
    {Topic::kConditions, "sg_msgs/msg/Conditions", true, 1},
    {Topic::kStatus, "sg_msgs/msg/Status", true, 1},
    {Topic::kActions, "sg_msgs/msg/Action", true, kActionsDepth},
}};

// The encapsulation of a serialized message: its XCDR version and whether
// it is in the other byte order than this machine's; nullopt for an
// encoding that is not plain CDR (parameter lists, delimited CDR2).
struct Encapsulation {
  std::uint32_t xcdr_version;
  bool bswap;
  std::size_t padding;  // bytes at the end that are not the message's
};
std::optional<Encapsulation> encapsulation_of(std::span<const std::uint8_t> b) {
  if (b.size() < 4 || b[0] != 0) return std::nullopt;
  constexpr bool kNativeLittle = std::endian::native == std::endian::little;
  const std::size_t padding = b[3] & 3U;
  switch (b[1]) {
    case 0x00: return Encapsulation{CDR_ENC_VERSION_1, kNativeLittle, padding};   // CDR_BE
    case 0x01: return Encapsulation{CDR_ENC_VERSION_1, !kNativeLittle, padding};  // CDR_LE
    case 0x06: return Encapsulation{CDR_ENC_VERSION_2, kNativeLittle, padding};   // CDR2_BE
    case 0x07: return Encapsulation{CDR_ENC_VERSION_2, !kNativeLittle, padding};  // CDR2_LE
    default: return std::nullopt;
  }
}

// The CDR of PoseArray_ outside a participant: a sertype with the ops of
// idlc's descriptor, as Cyclone builds one for a topic of that type.
class PoseArrayCdr {
 public:
  PoseArrayCdr() {
    const dds_topic_descriptor_t& d = sg_msgs_msg_dds__PoseArray__desc;
    type_.encoding_format = 0;  // plain CDR: PoseArray and what it holds are final
    type_.write_encoding_version = CDR_ENC_VERSION_1;
    type_.type.size = d.m_size;
    type_.type.align = d.m_align;
    type_.type.flagset = d.m_flagset;
    type_.type.keys = {0, nullptr};  // keyless, as every sg topic
    const std::uint32_t nops = dds_stream_countops(d.m_ops, d.m_nkeys, d.m_keys);
    ops_.assign(d.m_ops, d.m_ops + nops);
    type_.type.ops = {nops, ops_.data()};
  }
  PoseArrayCdr(const PoseArrayCdr&) = delete;
  PoseArrayCdr& operator=(const PoseArrayCdr&) = delete;

  // Validates and byte-swaps `payload` in place (dds_stream_normalize),
  // then reads it into `sample` (zeroed; free it whatever the result).
  bool read(std::vector<std::uint8_t>& payload, const Encapsulation& e, sg_msgs_msg_dds__PoseArray_& sample) const {
    std::uint32_t actual = 0;
    if (payload.empty() || payload.size() > UINT32_MAX) return false;
    if (!dds_stream_normalize(payload.data(), static_cast<std::uint32_t>(payload.size()), e.bswap, e.xcdr_version,
                              &type_, false, &actual)) {
      return false;
    }
    dds_istream_t is;
    dds_istream_init(&is, actual, payload.data(), e.xcdr_version);
    dds_stream_read_sample(&is, &sample, &type_);
    dds_istream_fini(&is);
    return true;
  }

 private:
  ddsi_sertype_default type_{};
  std::vector<std::uint32_t> ops_;
};

constexpr const char* kPoseType = "sg_msgs/msg/PoseArray";

Expected<std::vector<io::LogFrame>> read_mcap(const std::filesystem::path& file, std::vector<io::LogIssue>& issues,
                                              std::vector<std::string>& warnings) {
  Expected<io::mcap::Reader> reader = io::mcap::Reader::open(file);
  if (!reader) return reader.error();
  std::vector<io::LogFrame> frames;
  std::optional<std::uint16_t> poses;  // the channel read
  std::vector<std::string> others;     // further pose channels, not read
  std::uint32_t number = 0;
  auto is_pose_channel = [&](const io::mcap::Channel& c) {
    const auto s = reader->schemas().find(c.schema_id);
    return c.message_encoding == "cdr" && s != reader->schemas().end() && s->second.name == kPoseType;
  };
  const Expected<Ok> ok = reader->read_all([&](const io::mcap::MessageView& m) {
    const io::mcap::Channel& c = reader->channels().at(m.channel_id);
    if (!poses && is_pose_channel(c)) poses = c.id;
    if (!poses || m.channel_id != *poses) {
      if (is_pose_channel(c) && std::find(others.begin(), others.end(), c.topic) == others.end()) {
        others.push_back(c.topic);
      }
      return;
    }
    ++number;
    Expected<io::LogFrame> frame = pose_frame_from_cdr(m.data);
    if (!frame) {
      issues.push_back({number, frame.error().message + " (the message at offset " + std::to_string(m.offset) +
                                    (m.in_chunk ? " (chunk), " + std::to_string(*m.in_chunk) + " in it" : "") +
                                    "); frame skipped"});
      return;
    }
    frame->line = number;
    if (!frames.empty() && frame->t_ns < frames.back().t_ns) {
      issues.push_back({number, "t = " + io::exact_seconds_text(frame->t_ns) +
                                    " goes back in time (previous frame t = " +
                                    io::exact_seconds_text(frames.back().t_ns) + "); frame skipped"});
      return;
    }
    frames.push_back(std::move(*frame));
  });
  if (!ok) return ok.error();
  if (!poses) {
    bool named = false;
    for (const auto& [id, c] : reader->channels()) named = named || is_pose_channel(c);
    if (!named) {
      std::string topics;
      for (const auto& [id, c] : reader->channels()) topics += (topics.empty() ? "" : ", ") + c.topic;
      return Error{file.string() + ": no channel of " + kPoseType + " in CDR, the poses of a cell (its channels: " +
                   (topics.empty() ? std::string("none") : topics) + ")"};
    }
  }
  if (!others.empty()) {
    std::string list;
    for (const std::string& t : others) list += (list.empty() ? "" : ", ") + t;
    warnings.push_back(file.string() + ": only the poses of " + reader->channels().at(*poses).topic +
                       " are read, not those of " + list);
  }
  if (!reader->cut().empty()) {
    warnings.push_back(reader->cut() + "; the poses up to there are read (" + std::to_string(number) + " messages)");
  }
  return frames;
}

}  // namespace

std::span<const RecordedTopic> recorded_topics() { return kRecordedTopics; }

std::string_view message_definition(std::string_view ros_type) {
  for (const msgs::MessageDefinition& d : msgs::kMessageDefinitions) {
    if (ros_type == d.type) return d.text;
  }
  return {};
}

std::string offered_qos_profiles(const RecordedTopic& t) {
  // rosbag2's YAML of rclcpp::QoS (history 1 keep-last, reliability 1
  // reliable, durability 1 transient-local or 2 volatile, liveliness 1
  // automatic; unset durations as the largest ones).
  const std::string infinite = "\n    sec: 2147483647\n    nsec: 4294967295";
  return "- history: 1\n  depth: " + std::to_string(t.depth) + "\n  reliability: 1\n  durability: " +
         (t.transient_local ? "1" : "2") + "\n  deadline:" + infinite + "\n  lifespan:" + infinite +
         "\n  liveliness: 1\n  liveliness_lease_duration:" + infinite + "\n  avoid_ros_namespace_conventions: false";
}

std::optional<std::int64_t> header_stamp_ns(std::span<const std::uint8_t> b) {
  const std::optional<Encapsulation> e = encapsulation_of(b);
  if (!e || b.size() < 12) return std::nullopt;
  const bool little = b[1] == 0x01 || b[1] == 0x07;
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v |= std::uint32_t{b[at + (little ? i : 3 - i)]} << (8 * i);
    return v;
  };
  builtin_interfaces_msg_dds__Time_ stamp{};
  stamp.sec_ = static_cast<std::int32_t>(u32(4));
  stamp.nanosec_ = u32(8);
  return from_stamp(stamp);
}

Expected<io::LogFrame> pose_frame_from_cdr(std::span<const std::uint8_t> serialized, std::string* source,
                                           std::uint64_t* sequence_number) {
  static const PoseArrayCdr cdr;
  const std::optional<Encapsulation> e = encapsulation_of(serialized);
  if (!e) {
    return Error{"not a serialized message in plain CDR (its encapsulation header is not 00 00, 00 01, 00 06 or "
                 "00 07)"};
  }
  if (serialized.size() < 4 + e->padding) return Error{"shorter than its encapsulation header says"};
  std::vector<std::uint8_t> payload(serialized.begin() + 4, serialized.end() - static_cast<std::ptrdiff_t>(e->padding));
  sg_msgs_msg_dds__PoseArray_ sample{};
  const bool ok = cdr.read(payload, *e, sample);
  Expected<io::LogFrame> out = Error{"Cyclone DDS refuses it as the CDR of " + std::string(kPoseType) + " (" +
                                     std::to_string(serialized.size()) + " bytes)"};
  if (ok) {
    out = to_frame(sample);
    if (source != nullptr) *source = text_of(sample.source_);
    if (sequence_number != nullptr) *sequence_number = sample.sequence_number_;
  }
  dds_sample_free(&sample, &sg_msgs_msg_dds__PoseArray__desc, DDS_FREE_CONTENTS);
  return out;
}

bool is_mcap_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::array<char, io::mcap::kMagic.size()> head{};
  if (!in.read(head.data(), head.size())) return false;
  return std::memcmp(head.data(), io::mcap::kMagic.data(), 4) == 0;  // 0x89 "MCA": the rest is the reader's to check
}

Expected<std::vector<io::LogFrame>> read_recording(const std::filesystem::path& file,
                                                   std::vector<io::LogIssue>& issues,
                                                   std::vector<std::string>& warnings) {
  if (is_mcap_file(file)) return read_mcap(file, issues, warnings);
  return io::read_pose_log(file, issues);
}

}  // namespace sg::dds
