#include "sg/dds/dds_edge.hpp"

#include <cmath>
#include <limits>
#include <thread>

namespace sg::dds {
namespace {

std::string dds_error(const char* what, dds_return_t rc) {
  return std::string(what) + ": " + dds_strretcode(rc);
}

const dds_topic_descriptor_t* descriptor(Topic t) {
  switch (t) {
    case Topic::kPoses: return &sg_msgs_msg_dds__PoseArray__desc;
    case Topic::kSceneGraph: return &sg_msgs_msg_dds__SceneGraph__desc;
    case Topic::kEvents: return &sg_msgs_msg_dds__SceneGraphEvent__desc;
    case Topic::kStatus: return &sg_msgs_msg_dds__Status__desc;
  }
  return nullptr;
}

const char* name(Topic t) {
  switch (t) {
    case Topic::kPoses: return kPosesTopic;
    case Topic::kSceneGraph: return kSceneGraphTopic;
    case Topic::kEvents: return kEventsTopic;
    case Topic::kStatus: return kStatusTopic;
  }
  return "";
}

// docs/ARCHITECTURE.md's table: poses reliable keep-last 1 (per cell: the cell is
// the key); the graph and status reliable, transient-local, keep-last 1 so a
// late joiner gets them at once; events reliable, keep-last N.
dds_qos_t* qos_of(Topic t) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  switch (t) {
    case Topic::kPoses:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case Topic::kSceneGraph:
    case Topic::kStatus:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case Topic::kEvents:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kEventsDepth);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
  }
  return q;
}

}  // namespace

Expected<Participant> Participant::create(const std::optional<std::filesystem::path>& config) {
  Participant p;
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  if (config) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*config, ec)) {
      return Error{config->string() + ": no such DDS config file"};
    }
    domain = 0;
    const std::string uri = "file://" + std::filesystem::absolute(*config).string();
    p.domain_ = dds_create_domain(domain, uri.c_str());
    if (p.domain_ < 0) return Error{config->string() + ": " + dds_error("Cyclone DDS refused the config", p.domain_)};
  }
  p.participant_ = dds_create_participant(domain, nullptr, nullptr);
  if (p.participant_ < 0) {
    return Error{dds_error("cannot create a DDS participant (is the network config right?)", p.participant_)};
  }
  return p;
}

Participant::Participant(Participant&& other) noexcept
    : domain_(other.domain_), participant_(other.participant_) {
  for (int i = 0; i < 4; ++i) topics_[i] = other.topics_[i];
  other.domain_ = 0;
  other.participant_ = 0;
}

Participant::~Participant() {
  if (participant_ > 0) dds_delete(participant_);
  if (domain_ > 0) dds_delete(domain_);
}

// Topics are made when a tool first reads or writes them, so a participant
// holds only the topics it uses (under DDS Security, the ones its
// permissions name).
dds_entity_t Participant::topic_of(Topic t) const {
  dds_entity_t& topic = topics_[static_cast<int>(t)];
  if (topic <= 0) topic = dds_create_topic(participant_, descriptor(t), name(t), nullptr, nullptr);
  return topic;
}

namespace {
void set_history(dds_qos_t* q, std::int32_t depth) {
  if (depth == Participant::kKeepAll) {
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  }
}
}  // namespace

Expected<dds_entity_t> Participant::endpoint(bool writer, Topic t, std::optional<std::int32_t> history_depth) const {
  const std::string what = std::string(writer ? "cannot create a writer of " : "cannot create a reader of ") + name(t);
  const dds_entity_t topic = topic_of(t);
  if (topic < 0) return Error{dds_error(what.c_str(), topic)};
  dds_qos_t* q = qos_of(t);
  if (history_depth) set_history(q, *history_depth);
  const dds_entity_t e =
      writer ? dds_create_writer(participant_, topic, q, nullptr) : dds_create_reader(participant_, topic, q, nullptr);
  dds_delete_qos(q);
  if (e < 0) return Error{dds_error(what.c_str(), e)};
  return e;
}

Expected<dds_entity_t> Participant::reader(Topic t) const { return endpoint(false, t, std::nullopt); }
Expected<dds_entity_t> Participant::writer(Topic t) const { return endpoint(true, t, std::nullopt); }
Expected<dds_entity_t> Participant::reader(Topic t, std::int32_t history_depth) const {
  return endpoint(false, t, history_depth);
}
Expected<dds_entity_t> Participant::writer(Topic t, std::int32_t history_depth) const {
  return endpoint(true, t, history_depth);
}

Waiter::Waiter(const Participant& p, std::initializer_list<dds_entity_t> readers)
    : waitset_(dds_create_waitset(p.handle())) {
  for (const dds_entity_t r : readers) {
    const dds_entity_t c = dds_create_readcondition(r, DDS_ANY_STATE);
    dds_waitset_attach(waitset_, c, r);
    conditions_.push_back(c);
  }
}

Waiter::~Waiter() {
  for (const dds_entity_t c : conditions_) dds_delete(c);
  if (waitset_ > 0) dds_delete(waitset_);
}

void Waiter::wait(std::chrono::microseconds timeout) const {
  dds_waitset_wait(waitset_, nullptr, 0, DDS_USECS(timeout.count()));
}

bool wait_for_reader(dds_entity_t writer, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK && st.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::string stamp_range_problem(std::int64_t t_ns) {
  if (t_ns >= kStampMinNs && t_ns <= kStampMaxNs) return "";
  return "t = " + io::exact_seconds_text(t_ns) +
         " s does not fit the pose message's stamp (builtin_interfaces/Time: int32 seconds, " +
         io::exact_seconds_text(kStampMinNs) + " to " + io::exact_seconds_text(kStampMaxNs) +
         " s, in Unix time 1901-12-13 to 2038-01-19)";
}

bool to_stamp(std::int64_t t_ns, builtin_interfaces_msg_dds__Time_& out) noexcept {
  if (t_ns < kStampMinNs || t_ns > kStampMaxNs) return false;
  // Floor division: the nanoseconds stay in [0, 1e9) before the origin too.
  std::int64_t sec = t_ns / io::kNsPerSecond;
  std::int64_t nanosec = t_ns % io::kNsPerSecond;
  if (nanosec < 0) {
    nanosec += io::kNsPerSecond;
    --sec;
  }
  out.sec = static_cast<std::int32_t>(sec);
  out.nanosec = static_cast<std::uint32_t>(nanosec);
  return true;
}

std::int64_t from_stamp(const builtin_interfaces_msg_dds__Time_& stamp) noexcept {
  // |sec| <= 2^31 and nanosec < 2^32: at most about 2.1e18, inside int64.
  return std::int64_t{stamp.sec} * io::kNsPerSecond + std::int64_t{stamp.nanosec};
}

double graph_stamp(std::int64_t t_ns) noexcept {
  // Whole seconds and the rest apart (integers, exact), then one rounding:
  // the sum.
  const std::int64_t whole = t_ns / io::kNsPerSecond;
  const std::int64_t rest = t_ns % io::kNsPerSecond;
  return static_cast<double>(whole) + static_cast<double>(rest) / 1e9;
}

std::int64_t graph_stamp_ns(double stamp) noexcept {
  constexpr double kLimit = 9.2e9;  // seconds, just inside int64 nanoseconds
  if (std::isnan(stamp)) return 0;
  if (!(std::abs(stamp) < kLimit)) {
    return stamp < 0 ? std::numeric_limits<std::int64_t>::min() : std::numeric_limits<std::int64_t>::max();
  }
  return std::llround(stamp * 1e6) * 1000;
}

Expected<Ok> PoseArrayMessage::fill(std::string_view cell, std::uint64_t sequence_number, const io::LogFrame& frame) {
  builtin_interfaces_msg_dds__Time_ stamp{};
  if (!to_stamp(frame.t_ns, stamp)) return Error{stamp_range_problem(frame.t_ns)};
  objects_.resize(frame.objects.size());
  for (std::size_t i = 0; i < frame.objects.size(); ++i) {
    const io::LogObject& o = frame.objects[i];
    sg_msgs_msg_dds__ObjectPose_& m = objects_[i];
    copy_string(m.id, o.id);
    copy_string(m.type, o.type);
    for (int k = 0; k < 3; ++k) m.position[k] = o.p[k];
    for (int k = 0; k < 4; ++k) m.orientation[k] = o.q[k];
    m.closed = o.closed;  // -1 unknown, 0 open, 1 closed
  }
  copy_string(sample_.cell, cell);
  sample_.sequence_number = sequence_number;
  sample_.stamp = stamp;
  sample_.objects._maximum = static_cast<uint32_t>(objects_.size());
  sample_.objects._length = static_cast<uint32_t>(objects_.size());
  sample_.objects._buffer = objects_.data();
  sample_.objects._release = false;
  return Ok{};
}

io::LogFrame to_frame(const sg_msgs_msg_dds__PoseArray_& msg) {
  io::LogFrame f;
  f.t_ns = from_stamp(msg.stamp);
  f.objects.reserve(msg.objects._length);
  for (uint32_t i = 0; i < msg.objects._length; ++i) {
    const sg_msgs_msg_dds__ObjectPose_& m = msg.objects._buffer[i];
    io::LogObject o;
    o.id = m.id;
    o.type = m.type;
    for (int k = 0; k < 3; ++k) o.p[k] = m.position[k];
    for (int k = 0; k < 4; ++k) o.q[k] = m.orientation[k];
    o.closed = static_cast<std::int8_t>(m.closed < 0 ? -1 : (m.closed > 0 ? 1 : 0));
    f.objects.push_back(std::move(o));
  }
  return f;
}

std::vector<io::NamedTriplet> to_triplets(const dds_sequence_sg_msgs_msg_dds__Triplet_& seq) {
  std::vector<io::NamedTriplet> out;
  out.reserve(seq._length);
  for (uint32_t i = 0; i < seq._length; ++i) {
    out.push_back({seq._buffer[i].subject, seq._buffer[i].relation, seq._buffer[i].object});
  }
  return out;
}

void fill_triplets(std::span<const io::NamedTriplet> list, std::vector<sg_msgs_msg_dds__Triplet_>& storage,
                   dds_sequence_sg_msgs_msg_dds__Triplet_& seq) {
  storage.resize(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    copy_string(storage[i].subject, list[i].subject);
    copy_string(storage[i].relation, list[i].relation);
    copy_string(storage[i].object, list[i].object);
  }
  seq._maximum = static_cast<uint32_t>(storage.size());
  seq._length = static_cast<uint32_t>(storage.size());
  seq._buffer = storage.data();
  seq._release = false;
}

}  // namespace sg::dds
