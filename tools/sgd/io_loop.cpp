#include "io_loop.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <iostream>
#include <thread>

#include "sg/dds/pose_publisher.hpp"
#include "sg/io/text.hpp"
#include "sg/number_text.hpp"

namespace sg::service {
namespace {

double seconds_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::string hex(std::uint64_t v) {
  constexpr const char* kHex = "0123456789abcdef";
  std::string out = "0x0000000000000000";
  for (int i = 17; i >= 2; --i, v >>= 4) out[static_cast<std::size_t>(i)] = kHex[v & 0xF];
  return out;
}

// The QoS policy Cyclone names in an incompatible-QoS status.
const char* policy_name(dds_qos_policy_id_t id) {
  switch (id) {
    case DDS_DURABILITY_QOS_POLICY_ID: return "durability";
    case DDS_DEADLINE_QOS_POLICY_ID: return "deadline";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "latency budget";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case DDS_RELIABILITY_QOS_POLICY_ID: return "reliability (a best-effort writer, or a reliable reader of a best-effort topic)";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "destination order";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "presentation";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "data representation (XCDR1/XCDR2)";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID:
      return "type (the topic's type name with another layout: an old or foreign sg_msgs?)";
    default: return "QoS";
  }
}

// Says the first few lines of a kind, then every thousandth: the log must
// not drown the cell.
bool worth_saying(std::uint64_t n) { return n <= 20 || n % 1000 == 0; }

}  // namespace

Identity new_identity() {
  Identity id;
  id.run_id = dds::new_run_id();
  std::array<char, 256> host{};
  if (gethostname(host.data(), host.size() - 1) == 0) id.host = host.data();
  id.pid = static_cast<std::int32_t>(getpid());
  id.started_wall_ns = dds::wall_clock_ns();
  return id;
}

std::string describe(const OtherSgd& o) {
  return "sgd pid " + std::to_string(o.pid) + " on host '" + io::printable(o.host) + "', running for " +
         fixed_text(o.uptime_s, 1) + " s (run " + hex(o.run_id) + ")";
}

std::optional<OtherSgd> find_other_sgd(dds_entity_t status_reader, std::uint64_t own_run_id,
                                       std::chrono::milliseconds discovery) {
  const auto start = Clock::now();
  dds_subscription_matched_status_t matched{};
  while (Clock::now() - start < discovery) {
    if (dds_get_subscription_matched_status(status_reader, &matched) == DDS_RETCODE_OK && matched.current_count > 0) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (matched.current_count == 0) return std::nullopt;
  // A status writer is there: its transient-local sample comes at once; a
  // live sgd sends the next within a second.
  std::optional<OtherSgd> first;
  const auto deadline = Clock::now() + std::chrono::milliseconds(2500);
  while (Clock::now() < deadline) {
    std::optional<OtherSgd> fresh;
    dds::take_each<sg_msgs_msg_dds__Status_>(status_reader, [&](const sg_msgs_msg_dds__Status_& s) {
      if (s.run_id_ == own_run_id) return;
      const OtherSgd o{s.run_id_, s.host_, s.pid_, s.uptime_s_};
      if (!first) {
        first = o;
      } else if (o.run_id == first->run_id && o.uptime_s > first->uptime_s) {
        fresh = o;
      }
    });
    if (fresh) return fresh;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (first) {
    std::cerr << "sgd: warning: " << describe(*first)
              << " sent no status for 2.5 s: it is gone (its DDS lease has not run out yet); taking over the cell\n";
  }
  return std::nullopt;
}

IoLoop::IoLoop(const Service& s)
    : s_(s),
      waiter_(s.participant, {s.endpoints.poses}),  // requests: the listener
      intake_(s.model, s.loop.mailbox(),
              [this](const std::string& line) {
                ++log_lines_;
                if (worth_saying(log_lines_)) {
                  std::cerr << "sgd: " << line << (log_lines_ == 20 ? " (further reports: every 1000th)" : "") << '\n';
                }
              }),
      publisher_(s.identity.run_id),
      conditions_(s.model, s.endpoints.conditions, s.identity.run_id, s.condition_limits),
      next_status_(s.started),
      next_retire_(s.started),
      publications_(dds_create_reader(s.participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr)),
      subscriptions_(dds_create_reader(s.participant.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr)) {}

IoLoop::~IoLoop() { stop_listening(); }

void IoLoop::stop_listening() {
  // Cyclone returns once no callback of the listener runs any more.
  if (listener_ == nullptr) return;
  dds_set_listener(s_.endpoints.conditions.check_requests, nullptr);
  dds_set_listener(s_.endpoints.conditions.watch_requests, nullptr);
  dds_delete_listener(listener_);
  listener_ = nullptr;
}

bool IoLoop::ListenerBudget::may_answer(Clock::time_point now) noexcept {
  if (last != Clock::time_point{}) {
    const std::int64_t passed = std::chrono::duration_cast<std::chrono::nanoseconds>(now - last).count();
    debt_ns = std::max<std::int64_t>(0, debt_ns - passed / 2);
  }
  last = now;
  return debt_ns < 2'000'000;
}

void IoLoop::on_request(dds_entity_t, void* arg) {
  constexpr std::size_t kPerCall = 4;  // answered in one call at most
  auto* self = static_cast<IoLoop*>(arg);
  // Never waits for this loop: while it holds the service (answering what
  // queued up, folding changes), the requests stay in the reader for it and
  // the receive thread goes on bringing poses.
  std::unique_lock<std::mutex> lock(self->conditions_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    self->waiter_.wake();
    return;
  }
  const auto start = Clock::now();
  const bool answer = self->budget_.may_answer(start);
  self->conditions_.serve_arrived(answer ? kPerCall : 0);
  self->budget_.spent(Clock::now() - start);
  if (!answer || self->conditions_.queued() > 0) self->waiter_.wake();  // this loop answers the rest
}

Expected<Ok> IoLoop::configure() {
  // A failed check's reply waits for its measures: one cycle, and the I/O
  // loop's next wake; four periods and 50 ms when the cycle thread lags.
  const auto patience = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(4 * s_.model.config().period_s + 0.05));
  const std::lock_guard<std::mutex> lock(conditions_mutex_);
  conditions_.measure_with({&s_.loop.measure_requests(), &s_.loop.measure_replies(), patience});
  return conditions_.configure(s_.conditions);
}

int IoLoop::run() {
  // The I/O thread wakes on poses, and at least twice a cycle to drain the
  // change queue: the cycle thread makes no system call to wake it.
  const auto drain_every = std::chrono::microseconds(
      std::clamp<long>(static_cast<long>(s_.model.config().period_s * 1e6 / 2), 200, 5000));
  // Requests are answered where they arrive, on Cyclone's receive thread:
  // no hand-over to this thread on the way (docs/DDS.md "Answered where
  // they arrive"). This loop serves what must wait: a client that cannot
  // take its reply yet, the measures of a failed check.
  if (listener_ == nullptr) {
    listener_ = dds_create_listener(this);
    dds_lset_data_available(listener_, &IoLoop::on_request);
    dds_set_listener(s_.endpoints.conditions.check_requests, listener_);
    dds_set_listener(s_.endpoints.conditions.watch_requests, listener_);
  }
  // No request is taken once the loop ends: a reply it could not finish
  // (a failed check's measures come from the cycle thread) is not promised.
  struct StopListening {
    IoLoop& loop;
    ~StopListening() { loop.stop_listening(); }
  } stop_listening_at_the_end{*this};
  while (!tools::stop_requested()) {
    if (publisher_.snapshot_due()) publish_snapshot();  // first: the empty graph, event 0 (sgd is up)
    waiter_.wait(drain_every);
    take_poses();
    s_.loop.mailbox().publish();
    const auto now = Clock::now();
    if (now >= next_retire_) {
      intake_.retire(now);
      s_.loop.mailbox().publish();
      next_retire_ = now + std::chrono::milliseconds(100);
    }
    drain_changes();
    if (publisher_.snapshot_due()) publish_snapshot();
    {
      const std::lock_guard<std::mutex> lock(conditions_mutex_);
      conditions_.serve();
      if (now >= next_status_) conditions_.forget_gone_clients();
    }
    if (now >= next_status_) {
      watch_qos();
      watch_foreign_endpoints();
      publish_status();
      next_status_ += std::chrono::seconds(1);
      if (older_sgd_found()) return 1;
    }
  }
  return 0;
}

void IoLoop::take_poses() {
  const auto now = Clock::now();
  dds::take_each<sg_msgs_msg_dds__PoseArray_>(
      s_.endpoints.poses, [&](const sg_msgs_msg_dds__PoseArray_& msg) { intake_.take(msg, now); });
}

IoLoop::Change IoLoop::change_of(const ChangeRecord& rec) const {
  const bool attribute = rec.subject_appearance == rec.object_appearance;
  return {Key{rec.subject_appearance, !attribute, rec.relation.value(), rec.object_appearance},
          io::NamedTriplet{rec.subject.data(), s_.model.relation(rec.relation).name, rec.object.data()}};
}

void IoLoop::drain_changes() {
  ChangeRecord rec;
  auto names = [](std::vector<Change>& list) {
    std::sort(list.begin(), list.end(), [](const Change& a, const Change& b) { return a.first < b.first; });
    std::vector<io::NamedTriplet> out;
    out.reserve(list.size());
    for (Change& c : list) out.push_back(std::move(c.second));
    list.clear();
    return out;
  };
  while (s_.loop.changes().pop(rec)) {
    switch (rec.kind) {
      case ChangeRecord::kReset:
        graph_.clear();
        added_.clear();
        removed_.clear();
        publisher_.reset();  // a gap: subscribers heal from the snapshot
        with_conditions([&] { conditions_.reset(); });
        break;
      case ChangeRecord::kAdded: {
        Change c = change_of(rec);
        graph_.insert_or_assign(c.first, c.second);
        added_.push_back(std::move(c));
        with_conditions([&] { conditions_.take(rec); });
        break;
      }
      case ChangeRecord::kRemoved: {
        Change c = change_of(rec);
        graph_.erase(c.first);
        removed_.push_back(std::move(c));
        with_conditions([&] { conditions_.take(rec); });
        break;
      }
      case ChangeRecord::kEndOfCycle: {
        std::vector<io::NamedTriplet> added = names(added_), removed = names(removed_);
        if (const std::optional<dds::GraphEvent> ev =
                publisher_.end_cycle(rec.cycle, rec.stamp_ns, std::move(added), std::move(removed))) {
          dds_write(s_.endpoints.events, &event_message_.fill(*ev));
          with_conditions([&] { conditions_.end_cycle(ev->event_number, publisher_.event_number(), rec.stamp_ns); });
        } else {
          with_conditions([&] { conditions_.end_cycle(std::nullopt, publisher_.event_number(), rec.stamp_ns); });
        }
        break;
      }
    }
  }
}

void IoLoop::publish_snapshot() {
  std::vector<io::NamedTriplet> all;
  all.reserve(graph_.size());
  for (const auto& [key, t] : graph_) all.push_back(t);
  dds_write(s_.endpoints.graph, &graph_message_.fill(publisher_.snapshot(std::move(all))));
}

void IoLoop::watch_qos() {
  auto report = [&](const char* who, std::int32_t count, std::uint32_t policy) {
    std::cerr << "sgd: " << count << (count == 1 ? " endpoint" : " endpoints") << " of " << who
              << " cannot match sgd's: incompatible " << policy_name(static_cast<dds_qos_policy_id_t>(policy))
              << " (policy " << policy << ")"
              << " (docs/DDS.md lists each topic's QoS)\n";
  };
  dds_requested_incompatible_qos_status_t req{};
  if (dds_get_requested_incompatible_qos_status(s_.endpoints.poses, &req) == DDS_RETCODE_OK && req.total_count_change > 0) {
    incompatible_qos_ += static_cast<std::uint64_t>(req.total_count_change);
    report(dds::topic_name(dds::Topic::kPoses, s_.cell).c_str(), req.total_count_change, req.last_policy_id);
  }
  const std::pair<dds_entity_t, dds::Topic> writers[] = {{s_.endpoints.graph, dds::Topic::kSceneGraph},
                                                         {s_.endpoints.events, dds::Topic::kEvents},
                                                         {s_.endpoints.status, dds::Topic::kStatus},
                                                         {s_.endpoints.diagnostics, dds::Topic::kDiagnostics},
                                                         {s_.endpoints.conditions.conditions, dds::Topic::kConditions},
                                                         {s_.endpoints.conditions.check_replies, dds::Topic::kCheckReply},
                                                         {s_.endpoints.conditions.watch_replies, dds::Topic::kWatchReply}};
  for (const auto& [writer, topic] : writers) {
    dds_offered_incompatible_qos_status_t off{};
    if (dds_get_offered_incompatible_qos_status(writer, &off) == DDS_RETCODE_OK && off.total_count_change > 0) {
      incompatible_qos_ += static_cast<std::uint64_t>(off.total_count_change);
      report(dds::topic_name(topic, s_.cell).c_str(), off.total_count_change, off.last_policy_id);
    }
  }
  dds_sample_lost_status_t lost{};
  if (dds_get_sample_lost_status(s_.endpoints.poses, &lost) == DDS_RETCODE_OK) cyclone_lost_ = lost.total_count;
  dds_sample_rejected_status_t rejected{};
  if (dds_get_sample_rejected_status(s_.endpoints.poses, &rejected) == DDS_RETCODE_OK) {
    cyclone_rejected_ = rejected.total_count;
  }
}

void IoLoop::watch_foreign_endpoints() {
  using dds::Topic;
  const std::pair<Topic, const char*> topics[] = {
      {Topic::kPoses, sg_msgs_msg_dds__PoseArray__desc.m_typename},
      {Topic::kSceneGraph, sg_msgs_msg_dds__SceneGraph__desc.m_typename},
      {Topic::kEvents, sg_msgs_msg_dds__SceneGraphEvent__desc.m_typename},
      {Topic::kStatus, sg_msgs_msg_dds__Status__desc.m_typename},
      {Topic::kConditions, sg_msgs_msg_dds__Conditions__desc.m_typename},
      {Topic::kCheckRequest, sg_msgs_srv_dds__Check_Request__desc.m_typename},
      {Topic::kCheckReply, sg_msgs_srv_dds__Check_Response__desc.m_typename},
      {Topic::kWatchRequest, sg_msgs_srv_dds__Watch_Request__desc.m_typename},
      {Topic::kWatchReply, sg_msgs_srv_dds__Watch_Response__desc.m_typename}};
  auto check = [&](const dds_builtintopic_endpoint_t& e, const char* what) {
    const std::string_view name = dds::text_of(e.topic_name), type = dds::text_of(e.type_name);
    for (const auto& [topic, ours] : topics) {
      if (name != dds::topic_name(topic, s_.cell)) continue;
      // The last byte of a DDSI entity id says its kind: 0x02 a writer
      // and 0x07 a reader with a key (0x03, 0x04: without).
      const std::uint8_t kind = e.key.v[15];
      std::string why;
      if (kind == 0x02 || kind == 0x07) {
        why = "is keyed (an sg client built before the topics were keyless?)";
      } else if (type != ours) {
        why = "has type " + io::printable(type) + ", sgd's is " + ours;
      }
      if (!why.empty()) {
        ++incompatible_qos_;
        std::cerr << "sgd: a " << what << " of " << name << " " << why << "; it cannot match sgd's\n";
      }
    }
  };
  if (publications_ > 0) {
    dds::take_each<dds_builtintopic_endpoint_t>(publications_,
                                                [&](const dds_builtintopic_endpoint_t& e) { check(e, "writer"); });
  }
  if (subscriptions_ > 0) {
    dds::take_each<dds_builtintopic_endpoint_t>(subscriptions_,
                                                [&](const dds_builtintopic_endpoint_t& e) { check(e, "reader"); });
  }
}

void IoLoop::publish_status() {
  const auto& c = s_.loop.counters();
  const auto now = Clock::now();
  // step()'s compute times since the last status: p50, p99, max in us.
  std::vector<std::uint32_t> ns;
  std::uint32_t v = 0;
  while (s_.loop.compute_ns().pop(v)) ns.push_back(v);
  std::sort(ns.begin(), ns.end());
  auto pct = [&](double p) {
    return ns.empty() ? 0.0
                      : ns[std::min(ns.size() - 1, static_cast<std::size_t>(p * static_cast<double>(ns.size())))] /
                            1000.0;
  };

  sg_msgs_msg_dds__Status_ msg{};
  msg.header_ = dds::header(dds::wall_clock_ns(), false);
  msg.run_id_ = s_.identity.run_id;
  dds::copy_string(msg.host_, s_.identity.host);
  msg.pid_ = s_.identity.pid;
  msg.uptime_s_ = seconds_between(s_.started, now);
  msg.cycles_ = c.cycles.load();
  msg.overruns_ = c.overruns.load();
  msg.period_us_ = s_.model.config().period_s * 1e6;
  msg.compute_p50_us_ = pct(0.5);
  msg.compute_p99_us_ = pct(0.99);
  msg.compute_max_us_ = ns.empty() ? 0.0 : ns.back() / 1000.0;
  msg.frames_received_ = intake_.frames_received();
  msg.frames_lost_ = intake_.frames_lost() + cyclone_lost_;
  msg.frames_rejected_ = cyclone_rejected_;
  // What the cycle refused beyond the intake's checks (a race for the last
  // free slot) counts too.
  const std::uint64_t in_cycle = c.input_errors.load();
  msg.input_errors_ = intake_.refused_total() + in_cycle;
  std::vector<sg_msgs_msg_dds__InputErrorCount_> reasons;
  for (std::size_t i = 0; i < intake_.refused().size(); ++i) {
    if (intake_.refused()[i] == 0) continue;
    sg_msgs_msg_dds__InputErrorCount_ r{};
    dds::copy_string(r.reason_, refusal_name(static_cast<Refusal>(i)));
    r.count_ = intake_.refused()[i];
    reasons.push_back(r);
  }
  if (in_cycle > 0) {
    sg_msgs_msg_dds__InputErrorCount_ r{};
    dds::copy_string(r.reason_, "refused_in_cycle");
    r.count_ = in_cycle;
    reasons.push_back(r);
  }
  msg.input_errors_by_reason_ = {static_cast<uint32_t>(reasons.size()), static_cast<uint32_t>(reasons.size()),
                                 reasons.data(), false};
  msg.changes_dropped_ = c.changes_dropped.load();
  msg.objects_ = c.objects.load();
  msg.objects_removed_ = intake_.objects_removed();
  msg.objects_retired_ = intake_.objects_retired();
  msg.pool_used_ = c.pool_used.load();
  msg.pool_capacity_ = s_.model.config().max_triplets;
  msg.pool_full_ = c.pool_full.load();
  msg.plugin_errors_ = c.plugin_errors.load(std::memory_order_relaxed);
  if (first_plugin_error_.empty() && c.first_plugin_error_set.load(std::memory_order_acquire)) {
    const CycleCounters::FirstPluginError& f = c.first_plugin_error;
    first_plugin_error_ = plugin_error_text(s_.model, f.at, f.subject.data(), f.object.data());
    std::cerr << "sgd: plugin error: " << first_plugin_error_
              << " (the first; status counts the rest as plugin_errors; sg plugin-check tests the plugin alone)\n";
  }
  dds::copy_string(msg.first_plugin_error_, first_plugin_error_);
  msg.incompatible_qos_ = incompatible_qos_;
  std::vector<sg_msgs_msg_dds__SourceStatus_> sources;
  for (const auto& [name, src] : intake_.sources()) {
    sg_msgs_msg_dds__SourceStatus_ m{};
    dds::copy_string(m.name_, name);
    m.frames_ = src.frames;
    m.frames_lost_ = src.frames_lost;
    m.frames_refused_ = src.frames_refused;
    m.objects_refused_ = src.objects_refused;
    m.last_sequence_number_ = src.last_sequence_number;
    m.last_stamp_ = dds::clamped_stamp(src.last_stamp_ns);
    m.age_s_ = seconds_between(src.last_seen, now);
    sources.push_back(m);
  }
  msg.sources_ = {static_cast<uint32_t>(sources.size()), static_cast<uint32_t>(sources.size()), sources.data(), false};
  const std::vector<std::string> stale_ids = intake_.stale(now);
  std::vector<std::array<char, 64>> stale(stale_ids.size());
  for (std::size_t i = 0; i < stale_ids.size(); ++i) {
    std::memcpy(stale[i].data(), stale_ids[i].data(), std::min<std::size_t>(stale_ids[i].size(), 63));
  }
  msg.stale_objects_ = {static_cast<uint32_t>(stale.size()), static_cast<uint32_t>(stale.size()),
                        reinterpret_cast<char(*)[64]>(stale.data()), false};
  dds::copy_string(msg.realtime_, s_.realtime);
  with_conditions([&] {
    msg.requests_answered_ = conditions_.answered();
    msg.requests_refused_ = conditions_.refused();
    msg.request_queue_capacity_ = static_cast<std::uint32_t>(conditions_.queue_capacity());
    msg.watches_ = static_cast<std::uint32_t>(conditions_.watches().size());
    msg.watch_capacity_ = static_cast<std::uint32_t>(conditions_.watches().capacity());
    msg.watches_refused_ = conditions_.watches().refused();
  });
  dds_write(s_.endpoints.status, &msg);

  // The same for ROS 2's diagnostics tools (rqt_runtime_monitor, the
  // diagnostic aggregator): one DiagnosticStatus, its level from what grew
  // since the last one.
  const bool lost_changes = msg.pool_full_ > last_pool_full_ || msg.changes_dropped_ > last_changes_dropped_;
  const bool warn = msg.overruns_ > last_overruns_ || msg.input_errors_ > last_input_errors_ || !stale.empty() ||
                    incompatible_qos_ > 0 || msg.plugin_errors_ > last_plugin_errors_;
  last_plugin_errors_ = msg.plugin_errors_;
  std::string summary = lost_changes ? "triplets or changes lost (capacity.triplets too small?)"
                        : warn       ? "running, with problems: see the values"
                                     : "running";
  last_pool_full_ = msg.pool_full_;
  last_changes_dropped_ = msg.changes_dropped_;
  last_overruns_ = msg.overruns_;
  last_input_errors_ = msg.input_errors_;
  const std::vector<std::pair<std::string, std::string>> values = {
      {"cycles", std::to_string(msg.cycles_)},
      {"overruns", std::to_string(msg.overruns_)},
      {"period_us", number_text(msg.period_us_)},
      {"compute_p99_us", number_text(msg.compute_p99_us_)},
      {"frames_received", std::to_string(msg.frames_received_)},
      {"frames_lost", std::to_string(msg.frames_lost_)},
      {"input_errors", std::to_string(msg.input_errors_)},
      {"objects", std::to_string(msg.objects_)},
      {"stale_objects", std::to_string(stale.size())},
      {"objects_retired", std::to_string(msg.objects_retired_)},
      {"pool_used", std::to_string(msg.pool_used_) + "/" + std::to_string(msg.pool_capacity_)},
      {"plugin_errors", std::to_string(msg.plugin_errors_)},
      {"sources", std::to_string(sources.size())},
      {"run_id", hex(s_.identity.run_id)},
      {"pid", std::to_string(s_.identity.pid)},
      {"realtime", s_.realtime},
      {"requests_answered", std::to_string(msg.requests_answered_)},
      {"requests_refused", std::to_string(msg.requests_refused_)},
      {"watches", std::to_string(msg.watches_) + "/" + std::to_string(msg.watch_capacity_)},
      {"watches_refused", std::to_string(msg.watches_refused_)}};
  // Every string first, then the pointers the sample holds into them.
  std::vector<std::string> texts;
  for (const auto& [key, value] : values) {
    texts.push_back(key);
    texts.push_back(value);
  }
  texts.push_back("sg/" + s_.cell + ": sgd");
  texts.push_back(summary);
  texts.push_back(s_.identity.host);
  std::vector<diagnostic_msgs_msg_dds__KeyValue_> kv(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    kv[i].key_ = texts[2 * i].data();
    kv[i].value_ = texts[2 * i + 1].data();
  }
  const std::size_t n = texts.size();
  diagnostic_msgs_msg_dds__DiagnosticStatus_ st{};
  st.level_ = lost_changes ? 2 : (warn ? 1 : 0);  // DiagnosticStatus ERROR, WARN, OK
  st.name_ = texts[n - 3].data();
  st.message_ = texts[n - 2].data();
  st.hardware_id_ = texts[n - 1].data();
  st.values_ = {static_cast<uint32_t>(kv.size()), static_cast<uint32_t>(kv.size()), kv.data(), false};
  diagnostic_msgs_msg_dds__DiagnosticArray_ diag{};
  diag.header_ = msg.header_;
  diag.status_ = {1, 1, &st, false};
  dds_write(s_.endpoints.diagnostics, &diag);
}

bool IoLoop::older_sgd_found() {
  bool leave = false;
  dds::take_each<sg_msgs_msg_dds__Status_>(s_.endpoints.status_reader, [&](const sg_msgs_msg_dds__Status_& s) {
    if (s.run_id_ == s_.identity.run_id || leave) return;
    const OtherSgd other{s.run_id_, s.host_, s.pid_, s.uptime_s_};
    const std::int64_t other_started =
        dds::from_stamp(s.header_.stamp_) - static_cast<std::int64_t>(s.uptime_s_ * 1e9);
    const bool other_older = other_started < s_.identity.started_wall_ns ||
                             (other_started == s_.identity.started_wall_ns && other.run_id < s_.identity.run_id);
    if (other_older) {
      std::cerr << "sgd: cell '" << s_.cell << "' is served by an older " << describe(other)
                << "; this sgd, started later, stops\n";
      leave = true;
    } else {
      std::cerr << "sgd: warning: another " << describe(other) << " serves cell '" << s_.cell
                << "'; it started later and will stop\n";
    }
  });
  return leave;
}

void IoLoop::report_stop() const {
  const auto& c = s_.loop.counters();
  std::cerr << "sgd: stopped after " << c.cycles.load() << " cycles (" << c.overruns.load() << " overruns), "
            << intake_.frames_received() << " frames, " << publisher_.event_number() << " events, "
            << intake_.refused_total() + c.input_errors.load() << " input errors\n";
}

}  // namespace sg::service
