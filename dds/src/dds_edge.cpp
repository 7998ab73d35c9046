#include "sg/dds/dds_edge.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <mutex>
#include <random>
#include <set>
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
    case Topic::kDiagnostics: return &diagnostic_msgs_msg_dds__DiagnosticArray__desc;
    case Topic::kConditions: return &sg_msgs_msg_dds__Conditions__desc;
    case Topic::kCheckRequest: return &sg_msgs_srv_dds__Check_Request__desc;
    case Topic::kCheckReply: return &sg_msgs_srv_dds__Check_Response__desc;
    case Topic::kWatchRequest: return &sg_msgs_srv_dds__Watch_Request__desc;
    case Topic::kWatchReply: return &sg_msgs_srv_dds__Watch_Response__desc;
    case Topic::kActions: return &sg_msgs_msg_dds__Action__desc;
    case Topic::kCount: break;
  }
  return nullptr;
}

const char* leaf(Topic t) {
  switch (t) {
    case Topic::kPoses: return "poses";
    case Topic::kSceneGraph: return "scene_graph";
    case Topic::kEvents: return "scene_graph_events";
    case Topic::kStatus: return "status";
    case Topic::kDiagnostics: return "diagnostics";
    case Topic::kConditions: return "conditions";
    case Topic::kCheckRequest: return "checkRequest";
    case Topic::kCheckReply: return "checkReply";
    case Topic::kWatchRequest: return "watchRequest";
    case Topic::kWatchReply: return "watchReply";
    case Topic::kActions: return "actions";
    case Topic::kCount: break;
  }
  return "";
}

// docs/DDS.md's table: poses reliable keep-last kPosesDepth (every source of
// the cell shares the one history); the graph, the status and the
// diagnostics reliable, transient-local, keep-last 1 so a late joiner gets
// them at once; events reliable, keep-last N; actions reliable,
// transient-local, keep-last kActionsDepth. Writers write XCDR1 only (a
// ROS 2 node on rmw_cyclonedds reads nothing else); readers take both.
// Keep-last `depth`, transient-local: a late joiner gets the last `depth`
// samples. Cyclone keeps for late joiners what the durability service's
// history says (depth 1 by default), not the writer's history: both are
// set, as rmw_cyclonedds sets them.
void transient_local(dds_qos_t* q, std::int32_t depth) {
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED);
}

dds_qos_t* qos_of(Topic t, bool writer) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  switch (t) {
    case Topic::kPoses:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kPosesDepth);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case Topic::kSceneGraph:
    case Topic::kStatus:
    case Topic::kDiagnostics:
    case Topic::kConditions:
      transient_local(q, 1);
      break;
    case Topic::kEvents:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kEventsDepth);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case Topic::kActions:
      transient_local(q, kActionsDepth);
      break;
    // rmw_qos_profile_services_default: reliable, volatile, keep-last 10.
    case Topic::kCheckRequest:
    case Topic::kCheckReply:
    case Topic::kWatchRequest:
    case Topic::kWatchReply:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case Topic::kCount: break;
  }
  if (writer) {
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(q, 1, xcdr1);
  } else {
    const dds_data_representation_id_t both[] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(q, 2, both);
  }
  return q;
}

// Domain 0 made from a config file, shared by every participant of the
// process that names the same file (Cyclone makes a domain once per
// process), deleted with the last of them.
std::mutex g_domain_mutex;
dds_entity_t g_domain = 0;
std::string g_domain_uri;
int g_domain_users = 0;

Expected<dds_entity_t> acquire_domain(const std::string& uri) {
  const std::lock_guard<std::mutex> lock(g_domain_mutex);
  if (g_domain_users > 0) {
    if (uri != g_domain_uri) {
      return Error{"this process already runs DDS domain 0 with another config, " + g_domain_uri};
    }
    ++g_domain_users;
    return g_domain;
  }
  const dds_entity_t d = dds_create_domain(0, uri.c_str());
  if (d < 0) return Error{dds_error("Cyclone DDS refused the config", d)};
  g_domain = d;
  g_domain_uri = uri;
  g_domain_users = 1;
  return d;
}

void release_domain() {
  const std::lock_guard<std::mutex> lock(g_domain_mutex);
  if (--g_domain_users == 0) {
    dds_delete(g_domain);
    g_domain = 0;
  }
}

}  // namespace

namespace {
bool is_request(Topic t) { return t == Topic::kCheckRequest || t == Topic::kWatchRequest; }
bool is_reply(Topic t) { return t == Topic::kCheckReply || t == Topic::kWatchReply; }
}  // namespace

// rmw_cyclonedds rmw_node.cpp make_fqtopic(): "rq" + service + "Request",
// "rr" + service + "Reply"; "rt" + topic.
std::string topic_name(Topic t, std::string_view cell) {
  if (t == Topic::kDiagnostics) return "rt/diagnostics";
  const char* prefix = is_request(t) ? "rq/sg/" : is_reply(t) ? "rr/sg/" : "rt/sg/";
  return prefix + std::string(cell) + "/" + leaf(t);
}

std::string ros_topic_name(Topic t, std::string_view cell) {
  std::string name = topic_name(t, cell).substr(2);
  if (is_request(t)) name.resize(name.size() - std::string_view("Request").size());
  if (is_reply(t)) name.resize(name.size() - std::string_view("Reply").size());
  return name;
}

std::string cyclonedds_uri_problem() {
  const char* env = std::getenv("CYCLONEDDS_URI");
  if (env == nullptr) return "";
  // A comma-separated list of files (file://PATH or PATH) and inline XML.
  const std::string uri = env;
  std::size_t from = 0;
  while (from <= uri.size()) {
    std::size_t to = uri.find(',', from);
    if (to == std::string::npos) to = uri.size();
    std::string item = uri.substr(from, to - from);
    from = to + 1;
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front()))) item.erase(0, 1);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.back()))) item.pop_back();
    if (item.empty() || item.front() == '<' || item.find('$') != std::string::npos) continue;
    if (item.rfind("file://", 0) == 0) item.erase(0, 7);
    std::error_code ec;
    if (!std::filesystem::exists(item, ec)) return "CYCLONEDDS_URI names " + item + ": no such file";
    if (std::filesystem::is_directory(item, ec)) return "CYCLONEDDS_URI names " + item + ": a directory, not a file";
    if (!std::ifstream(item).good()) return "CYCLONEDDS_URI names " + item + ": cannot be read";
  }
  return "";
}

Expected<Participant> Participant::create(const std::optional<std::filesystem::path>& config, std::string_view cell,
                                          bool* bad_config) {
  if (bad_config != nullptr) *bad_config = true;
  Participant p;
  p.cell_ = cell;
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  if (config) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*config, ec)) {
      return Error{config->string() + ": no such DDS config file"};
    }
    domain = 0;
    const std::string uri = "file://" + std::filesystem::absolute(*config).string();
    Expected<dds_entity_t> d = acquire_domain(uri);
    if (!d) return Error{config->string() + ": " + d.error().message};
    p.domain_ = *d;
  }
  if (!config) {
    if (const std::string why = cyclonedds_uri_problem(); !why.empty()) return Error{why};
  }
  // Without --dds-config, a config from CYCLONEDDS_URI is read here: a
  // failure with one set is most likely its fault.
  if (bad_config != nullptr) *bad_config = !config && std::getenv("CYCLONEDDS_URI") != nullptr;
  p.participant_ = dds_create_participant(domain, nullptr, nullptr);
  if (p.participant_ < 0) {
    return Error{dds_error("cannot create a DDS participant (is the network config right?)", p.participant_)};
  }
  return p;
}

Participant::Participant(Participant&& other) noexcept
    : domain_(other.domain_), participant_(other.participant_), cell_(std::move(other.cell_)), topics_(other.topics_) {
  other.domain_ = 0;
  other.participant_ = 0;
}

Participant::~Participant() {
  if (participant_ > 0) dds_delete(participant_);
  if (domain_ > 0) release_domain();
}

// Topics are made when a tool first reads or writes them, so a participant
// holds only the topics it uses (under DDS Security, the ones its
// permissions name).
dds_entity_t Participant::topic_of(Topic t) const {
  dds_entity_t& topic = topics_[static_cast<std::size_t>(t)];
  if (topic <= 0) topic = dds_create_topic(participant_, descriptor(t), topic_name(t, cell_).c_str(), nullptr, nullptr);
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

Expected<dds_entity_t> Participant::endpoint(bool writer, Topic t, std::optional<std::int32_t> history_depth,
                                             std::string_view user_data) const {
  const std::string what =
      std::string(writer ? "cannot create a writer of " : "cannot create a reader of ") + topic_name(t, cell_);
  const dds_entity_t topic = topic_of(t);
  if (topic < 0) return Error{dds_error(what.c_str(), topic)};
  dds_qos_t* q = qos_of(t, writer);
  if (history_depth) set_history(q, *history_depth);
  if (!user_data.empty()) dds_qset_userdata(q, user_data.data(), user_data.size());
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
Expected<dds_entity_t> Participant::reader(Topic t, std::int32_t history_depth, std::string_view user_data) const {
  return endpoint(false, t, history_depth, user_data);
}
Expected<dds_entity_t> Participant::writer(Topic t, std::int32_t history_depth, std::string_view user_data) const {
  return endpoint(true, t, history_depth, user_data);
}

std::vector<std::string> Participant::cells_seen(std::chrono::milliseconds wait) const {
  std::set<std::string> cells;
  const dds_entity_t reader = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  if (reader < 0) return {};
  const std::string prefix = "rt/sg/", suffix = "/scene_graph";
  const auto deadline = std::chrono::steady_clock::now() + wait;
  do {
    take_each<dds_builtintopic_endpoint_t>(reader, [&](const dds_builtintopic_endpoint_t& e) {
      const std::string_view name = text_of(e.topic_name);
      if (name.size() > prefix.size() + suffix.size() && name.substr(0, prefix.size()) == prefix &&
          name.substr(name.size() - suffix.size()) == suffix) {
        cells.emplace(name.substr(prefix.size(), name.size() - prefix.size() - suffix.size()));
      }
    });
    if (!cells.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < deadline);
  dds_delete(reader);
  return {cells.begin(), cells.end()};
}

Waiter::Waiter(const Participant& p, std::initializer_list<dds_entity_t> readers)
    : waitset_(dds_create_waitset(p.handle())), guard_(dds_create_guardcondition(p.handle())) {
  for (const dds_entity_t r : readers) {
    const dds_entity_t c = dds_create_readcondition(r, DDS_ANY_STATE);
    dds_waitset_attach(waitset_, c, r);
    conditions_.push_back(c);
  }
  dds_waitset_attach(waitset_, guard_, guard_);
}

Waiter::~Waiter() {
  for (const dds_entity_t c : conditions_) dds_delete(c);
  if (guard_ > 0) dds_delete(guard_);
  if (waitset_ > 0) dds_delete(waitset_);
}

void Waiter::wait(std::chrono::microseconds timeout) const {
  dds_waitset_wait(waitset_, nullptr, 0, DDS_USECS(timeout.count()));
  bool woken = false;
  dds_take_guardcondition(guard_, &woken);  // reset: the next wait() waits again
}

void Waiter::wake() const { dds_set_guardcondition(guard_, true); }

bool publication_matched(dds_entity_t reader, dds_instance_handle_t writer) {
  std::array<dds_instance_handle_t, 64> handles{};
  const dds_return_t n = dds_get_matched_publications(reader, handles.data(), handles.size());
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, static_cast<dds_return_t>(handles.size())); ++i) {
    if (handles[static_cast<std::size_t>(i)] == writer) return true;
  }
  return false;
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
  out.sec_ = static_cast<std::int32_t>(sec);
  out.nanosec_ = static_cast<std::uint32_t>(nanosec);
  return true;
}

std::int64_t from_stamp(const builtin_interfaces_msg_dds__Time_& stamp) noexcept {
  // |sec| <= 2^31 and nanosec < 2^32: at most about 2.1e18, inside int64.
  return std::int64_t{stamp.sec_} * io::kNsPerSecond + std::int64_t{stamp.nanosec_};
}

builtin_interfaces_msg_dds__Time_ clamped_stamp(std::int64_t t_ns) noexcept {
  builtin_interfaces_msg_dds__Time_ out{};
  to_stamp(std::clamp(t_ns, kStampMinNs, kStampMaxNs), out);
  return out;
}

std::uint64_t new_run_id() {
  std::random_device device;
  const std::uint64_t r = (static_cast<std::uint64_t>(device()) << 32) ^ device() ^
                          static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  return r == 0 ? 1 : r;
}

std::int64_t wall_clock_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std_msgs_msg_dds__Header_ header(std::int64_t t_ns, bool world) noexcept {
  std_msgs_msg_dds__Header_ h{};
  h.stamp_ = clamped_stamp(t_ns);
  static char kWorld[] = "world";
  static char kEmpty[] = "";
  h.frame_id_ = world ? kWorld : kEmpty;
  return h;
}

Expected<Ok> PoseArrayMessage::fill(std::string_view source, std::uint64_t sequence_number, const io::LogFrame& frame) {
  builtin_interfaces_msg_dds__Time_ stamp{};
  if (!to_stamp(frame.t_ns, stamp)) return Error{stamp_range_problem(frame.t_ns)};
  const std::size_t n = frame.objects.size();
  strings_.resize(2 * n + frame.removed.size());
  objects_.resize(n);
  removed_.resize(frame.removed.size());
  for (std::size_t i = 0; i < n; ++i) {
    const io::LogObject& o = frame.objects[i];
    sg_msgs_msg_dds__ObjectPose_& m = objects_[i];
    strings_[2 * i] = o.id;
    strings_[2 * i + 1] = o.type;
    m.id_ = strings_[2 * i].data();
    m.type_ = strings_[2 * i + 1].data();
    m.pose_.position_ = {o.p[0], o.p[1], o.p[2]};
    m.pose_.orientation_ = {o.q[0], o.q[1], o.q[2], o.q[3]};
    m.closed_ = static_cast<std::uint8_t>(o.closed);  // int8 on the wire: -1 unknown, 0 open, 1 closed
  }
  for (std::size_t i = 0; i < frame.removed.size(); ++i) {
    strings_[2 * n + i] = frame.removed[i];
    removed_[i] = strings_[2 * n + i].data();
  }
  source_ = source;
  sample_.header_ = header(frame.t_ns);
  sample_.header_.stamp_ = stamp;
  sample_.source_ = source_.data();
  sample_.sequence_number_ = sequence_number;
  sample_.objects_._maximum = sample_.objects_._length = static_cast<uint32_t>(n);
  sample_.objects_._buffer = objects_.data();
  sample_.objects_._release = false;
  sample_.removed_._maximum = sample_.removed_._length = static_cast<uint32_t>(removed_.size());
  sample_.removed_._buffer = removed_.data();
  sample_.removed_._release = false;
  return Ok{};
}

io::LogFrame to_frame(const sg_msgs_msg_dds__PoseArray_& msg) {
  io::LogFrame f;
  f.t_ns = from_stamp(msg.header_.stamp_);
  f.objects.reserve(msg.objects_._length);
  for (uint32_t i = 0; i < msg.objects_._length; ++i) {
    const sg_msgs_msg_dds__ObjectPose_& m = msg.objects_._buffer[i];
    io::LogObject o;
    o.id = text_of(m.id_);
    o.type = text_of(m.type_);
    o.p = {m.pose_.position_.x_, m.pose_.position_.y_, m.pose_.position_.z_};
    o.q = {m.pose_.orientation_.x_, m.pose_.orientation_.y_, m.pose_.orientation_.z_, m.pose_.orientation_.w_};
    const auto closed = static_cast<std::int8_t>(m.closed_);
    o.closed = static_cast<std::int8_t>(closed < 0 ? -1 : (closed > 0 ? 1 : 0));
    f.objects.push_back(std::move(o));
  }
  f.removed.reserve(msg.removed_._length);
  for (uint32_t i = 0; i < msg.removed_._length; ++i) f.removed.emplace_back(text_of(msg.removed_._buffer[i]));
  return f;
}

std::vector<io::NamedTriplet> to_triplets(const dds_sequence_sg_msgs_msg_dds__Triplet_& seq) {
  std::vector<io::NamedTriplet> out;
  out.reserve(seq._length);
  for (uint32_t i = 0; i < seq._length; ++i) {
    out.push_back({seq._buffer[i].subject_, seq._buffer[i].relation_, seq._buffer[i].object_});
  }
  return out;
}

void fill_triplets(std::span<const io::NamedTriplet> list, std::vector<sg_msgs_msg_dds__Triplet_>& storage,
                   dds_sequence_sg_msgs_msg_dds__Triplet_& seq) {
  storage.resize(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    copy_string(storage[i].subject_, list[i].subject);
    copy_string(storage[i].relation_, list[i].relation);
    copy_string(storage[i].object_, list[i].object);
  }
  seq._maximum = static_cast<uint32_t>(storage.size());
  seq._length = static_cast<uint32_t>(storage.size());
  seq._buffer = storage.data();
  seq._release = false;
}

GraphSnapshot to_snapshot(const sg_msgs_msg_dds__SceneGraph_& msg) {
  return GraphSnapshot{msg.run_id_, msg.cycle_, msg.event_number_, from_stamp(msg.header_.stamp_),
                       to_triplets(msg.triplets_)};
}

GraphEvent to_event(const sg_msgs_msg_dds__SceneGraphEvent_& msg) {
  return GraphEvent{msg.run_id_,           msg.event_number_,        msg.cycle_, from_stamp(msg.header_.stamp_),
                    to_triplets(msg.added_), to_triplets(msg.removed_)};
}

const sg_msgs_msg_dds__SceneGraph_& SceneGraphMessage::fill(const GraphSnapshot& s) {
  sample_.header_ = header(s.stamp_ns);
  sample_.run_id_ = s.run_id;
  sample_.cycle_ = s.cycle;
  sample_.event_number_ = s.event_number;
  fill_triplets(s.triplets, storage_, sample_.triplets_);
  return sample_;
}

const sg_msgs_msg_dds__SceneGraphEvent_& SceneGraphEventMessage::fill(const GraphEvent& e) {
  sample_.header_ = header(e.stamp_ns);
  sample_.run_id_ = e.run_id;
  sample_.event_number_ = e.event_number;
  sample_.cycle_ = e.cycle;
  fill_triplets(e.added, added_, sample_.added_);
  fill_triplets(e.removed, removed_, sample_.removed_);
  return sample_;
}

}  // namespace sg::dds
