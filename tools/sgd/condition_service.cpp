#include "condition_service.hpp"

#include <algorithm>
#include <cstring>

#include "sg/io/text.hpp"
#include "sg/pose.hpp"

namespace sg::service {

// --- GraphHistory

void GraphHistory::reset() {
  graph_ = Counted{cond::Graph(*model_), {}};
  events_.clear();
  pending_ = Event{};
}

bool GraphHistory::Counted::insert(const Fact& f, bool& objects) {
  const auto object = [&](const std::string& id, TypeId type) -> std::optional<std::uint32_t> {
    if (const auto o = graph.find(id)) return o;
    const auto o = graph.add_object(id, type);  // an id of the cycle thread's: it fits
    if (!o) return std::nullopt;
    if (*o >= uses.size()) uses.resize(*o + 1, 0);
    uses[*o] = 0;
    objects = true;
    return o;
  };
  const std::optional<std::uint32_t> s = object(f.subject, f.subject_type);
  const std::optional<std::uint32_t> o = f.object == f.subject ? s : object(f.object, f.object_type);
  if (!s || !o || graph.holds(f.relation, *s, *o) || !graph.insert(*s, f.relation, *o)) return false;
  ++uses[*s];
  if (*o != *s) ++uses[*o];
  return true;
}

bool GraphHistory::Counted::erase(const Fact& f, bool& objects) {
  const std::optional<std::uint32_t> s = graph.find(f.subject), o = graph.find(f.object);
  if (!s || !o || !graph.remove(*s, f.relation, *o)) return false;
  const auto release = [&](std::uint32_t x) {
    if (--uses[x] == 0) {
      graph.remove_object(x);
      objects = true;
    }
  };
  release(*s);
  if (*o != *s) release(*o);
  return true;
}

void GraphHistory::add(Fact f) {
  // Only what is new is recorded: undoing the event removes what it added.
  if (graph_.insert(f, pending_objects_changed_)) pending_.added.push_back(std::move(f));
}

void GraphHistory::remove(const Fact& f) {
  if (graph_.erase(f, pending_objects_changed_)) pending_.removed.push_back(f);
}

void GraphHistory::end_event(std::uint64_t number, std::int64_t stamp_ns) {
  changed_relations_.clear();
  for (const auto* list : {&pending_.added, &pending_.removed}) {
    for (const Fact& f : *list) {
      if (std::find(changed_relations_.begin(), changed_relations_.end(), f.relation) == changed_relations_.end()) {
        changed_relations_.push_back(f.relation);
      }
    }
  }
  objects_changed_ = pending_objects_changed_;
  pending_objects_changed_ = false;
  added_triplets_.clear();
  removed_triplets_.clear();
  if (!objects_changed_) {  // every object of the event's triplets is still in the graph
    const auto triplet = [&](const Fact& f) {
      return Triplet{ObjectIndex(*graph_.graph.find(f.subject)), f.relation, ObjectIndex(*graph_.graph.find(f.object))};
    };
    for (const Fact& f : pending_.added) added_triplets_.push_back(triplet(f));
    for (const Fact& f : pending_.removed) removed_triplets_.push_back(triplet(f));
  }
  pending_.number = number;
  pending_.stamp_ns = stamp_ns;
  events_.push_back(std::move(pending_));
  pending_ = Event{};
  newest_ = number;
  while (events_.size() > depth_) {
    oldest_ = events_.front().number;
    base_stamp_ns_ = events_.front().stamp_ns;
    events_.pop_front();
  }
}

void GraphHistory::rebase(std::uint64_t number, std::int64_t stamp_ns) {
  events_.clear();
  pending_ = Event{};
  newest_ = oldest_ = number;
  base_stamp_ns_ = stamp_ns;
  changed_relations_.clear();
  added_triplets_.clear();
  removed_triplets_.clear();
  objects_changed_ = true;  // everything may have changed
  pending_objects_changed_ = false;
}

std::int64_t GraphHistory::stamp_ns(std::uint64_t number) const {
  for (const Event& e : events_) {
    if (e.number == number) return e.stamp_ns;
  }
  return base_stamp_ns_;
}

cond::Graph GraphHistory::graph_at(std::uint64_t number) const {
  // The newest graph with the events after `number` undone, newest first.
  Counted g = graph_;
  bool objects = false;
  for (auto e = events_.rbegin(); e != events_.rend() && e->number > number; ++e) {
    for (const Fact& f : e->added) g.erase(f, objects);
    for (const Fact& f : e->removed) g.insert(f, objects);
  }
  return std::move(g.graph);
}

// --- ConditionService

namespace {

// Owning storage for a Check_Response_ sample.
struct CheckReply {
  sg_msgs_srv_dds__Check_Response_ msg{};
  std::string error, explanation;
  std::vector<std::array<char, 64>> variables, nearest;
  std::vector<std::vector<std::array<char, 64>>> binding_values;
  std::vector<sg_msgs_msg_dds__Binding_> bindings;
  std::vector<std::string> literal_texts, missing, present, warnings;
  std::vector<sg_msgs_msg_dds__Literal_> literals;
  std::vector<char*> missing_p, present_p, warnings_p;
  struct ReasonText {
    std::string atom;
    bool must_hold = true;
    std::string why;
  };
  std::vector<ReasonText> reasons;
  std::vector<sg_msgs_msg_dds__Reason_> reason_msgs;

  static std::array<char, 64> id(std::string_view s) {
    std::array<char, 64> out{};
    std::memcpy(out.data(), s.data(), std::min<std::size_t>(s.size(), 63));
    return out;
  }
  static void ids(const std::vector<std::string>& in, std::vector<std::array<char, 64>>& out, std::size_t max) {
    for (std::size_t i = 0; i < std::min(in.size(), max); ++i) out.push_back(id(in[i]));
  }
  template <typename Seq, typename T>
  static void seq(Seq& s, std::vector<T>& v) {
    s = {static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()), v.data(), false};
  }
  static void seq(dds_sequence_string63& s, std::vector<std::array<char, 64>>& v) {
    s = {static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()), reinterpret_cast<char(*)[64]>(v.data()),
         false};
  }
  static void strings(dds_sequence_string& s, std::vector<std::string>& texts, std::vector<char*>& ptrs) {
    for (std::string& t : texts) ptrs.push_back(t.data());
    s = {static_cast<uint32_t>(ptrs.size()), static_cast<uint32_t>(ptrs.size()), ptrs.data(), false};
  }
  const sg_msgs_srv_dds__Check_Response_& fill() {
    msg.error_ = error.data();
    msg.explanation_ = explanation.data();
    seq(msg.variables_, variables);
    seq(msg.nearest_, nearest);
    for (auto& v : binding_values) {
      sg_msgs_msg_dds__Binding_ b{};
      seq(b.values_, v);
      bindings.push_back(b);
    }
    seq(msg.bindings_, bindings);
    literals.clear();
    for (std::size_t i = 0; i < literal_texts.size(); ++i) literals.push_back({literal_texts[i].data(), literal_holds[i]});
    seq(msg.literals_, literals);
    strings(msg.missing_, missing, missing_p);
    strings(msg.present_, present, present_p);
    strings(msg.warnings_, warnings, warnings_p);
    reason_msgs.clear();
    for (ReasonText& r : reasons) reason_msgs.push_back({r.atom.data(), r.must_hold, r.why.data()});
    seq(msg.reasons_, reason_msgs);
    return msg;
  }
  std::vector<bool> literal_holds;
};

constexpr std::size_t kMaxVariables = 64;  // the bound of the reply's variables
constexpr std::uint32_t kMaxBindings = 1024;
constexpr std::size_t kMaxReasons = 16;  // the bound of the reply's reasons

std::string bounded_text(const char* s, std::size_t n) { return std::string(s, strnlen(s, n)); }

}  // namespace

ConditionService::ConditionService(const CellModel& model, ConditionEndpoints endpoints, std::uint64_t run_id,
                                   const ConditionLimits& limits)
    : model_(model),
      ep_(endpoints),
      run_id_(run_id),
      limits_(limits),
      history_(model, limits.history_events),
      watches_(model, limits.watch_capacity),
      queue_(limits.queue_capacity) {}

Expected<Ok> ConditionService::configure(cond::CellConditions conditions) {
  cell_ = std::move(conditions);
  std::vector<std::uint32_t> flipped;
  std::vector<std::string> added;
  for (const cond::Watch& w : cell_.watches) {
    if (Expected<std::uint32_t> id = add_watch(w.name, w.condition, true, 0, flipped); !id) {
      return Error{"watch '" + w.name + "': " + id.error().message};
    }
    added.push_back(w.name);
  }
  if (!added.empty()) publish_conditions(flipped, added, {});
  return Ok{};
}

void ConditionService::take(const ChangeRecord& rec) {
  Fact f{rec.subject.data(), rec.subject_type, rec.relation, rec.object.data(), rec.object_type};
  if (rec.kind == ChangeRecord::kAdded) {
    history_.add(std::move(f));
  } else if (rec.kind == ChangeRecord::kRemoved) {
    history_.remove(f);
  }
}

void ConditionService::end_cycle(std::optional<std::uint64_t> event, std::uint64_t standing_at, std::int64_t stamp_ns) {
  if (event) {
    history_.end_event(*event, stamp_ns);
  } else {
    history_.rebase(standing_at, stamp_ns);
  }
  if (watches_.size() == 0) return;
  // Told the event's triplets: only the watches with an atom that could
  // read one of them are evaluated again (docs/CONDITIONS.md "Watch sets").
  watches_.update(history_.graph(), history_.added_triplets(), history_.removed_triplets(),
                  history_.objects_changed());
  if (watches_.flips().empty()) return;
  std::vector<std::uint32_t> flipped;
  for (const cond::WatchFlip& f : watches_.flips()) {
    watch_info_[f.watch].since = history_.newest();
    flipped.push_back(f.watch);
  }
  publish_conditions(flipped, {}, {});
}

Expected<std::uint32_t> ConditionService::add_watch(std::string name, cond::Condition condition, bool from_config,
                                                    dds_instance_handle_t owner, std::vector<std::uint32_t>& flipped) {
  const std::vector<RelationId> relations = condition.relations();
  Expected<std::uint32_t> id = watches_.add(std::move(name), std::move(condition));
  if (!id) return id;
  watch_info_[*id] = WatchInfo{from_config, owner, history_.newest()};
  // Its first truth, at the newest event: the other watches the update
  // evaluates again stand as they were (the graph did not change since).
  watches_.update(history_.graph(), relations, relations.empty());
  for (const cond::WatchFlip& f : watches_.flips()) {
    if (f.watch != *id) flipped.push_back(f.watch);
  }
  return id;
}

void ConditionService::publish_conditions(const std::vector<std::uint32_t>& flipped,
                                          const std::vector<std::string>& added,
                                          const std::vector<std::string>& removed) {
  std::vector<std::uint32_t> ids;
  for (const auto& [id, info] : watch_info_) ids.push_back(id);
  std::sort(ids.begin(), ids.end(),
            [&](std::uint32_t a, std::uint32_t b) { return watches_.name(a) < watches_.name(b); });
  std::vector<sg_msgs_msg_dds__WatchState_> states(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    sg_msgs_msg_dds__WatchState_& s = states[i];
    dds::copy_string(s.name_, watches_.name(ids[i]));
    s.condition_ = const_cast<char*>(watches_.condition(ids[i]).text.c_str());
    s.holds_ = watches_.holds(ids[i]);
    s.since_event_number_ = watch_info_[ids[i]].since;
    s.flipped_ = std::find(flipped.begin(), flipped.end(), ids[i]) != flipped.end();
    s.origin_ = watch_info_[ids[i]].from_config ? sg_msgs_msg_dds__WatchState_Constants_ORIGIN_CONFIG_
                                                : sg_msgs_msg_dds__WatchState_Constants_ORIGIN_CLIENT_;
  }
  auto names = [](const std::vector<std::string>& in) {
    std::vector<std::array<char, 256>> out(std::min<std::size_t>(in.size(), 1024));
    for (std::size_t i = 0; i < out.size(); ++i) {
      std::memcpy(out[i].data(), in[i].data(), std::min<std::size_t>(in[i].size(), 255));
    }
    return out;
  };
  std::vector<std::array<char, 256>> a = names(added), r = names(removed);
  sg_msgs_msg_dds__Conditions_ msg{};
  msg.header_ = dds::header(history_.stamp_ns(history_.newest()));
  msg.run_id_ = run_id_;
  msg.event_number_ = history_.newest();
  msg.watches_ = {static_cast<uint32_t>(states.size()), static_cast<uint32_t>(states.size()), states.data(), false};
  msg.added_ = {static_cast<uint32_t>(a.size()), static_cast<uint32_t>(a.size()),
                reinterpret_cast<char(*)[256]>(a.data()), false};
  msg.removed_ = {static_cast<uint32_t>(r.size()), static_cast<uint32_t>(r.size()),
                  reinterpret_cast<char(*)[256]>(r.data()), false};
  dds_write(ep_.conditions, &msg);
}

void ConditionService::take_requests() {
  const auto now = Clock::now();
  dds::take_each<sg_msgs_srv_dds__Check_Request_>(
      ep_.check_requests, [&](const sg_msgs_srv_dds__Check_Request_& m, const dds_sample_info_t& info) {
        Request r;
        r.header = dds::header_of(m);
        r.writer = info.publication_handle;
        r.arrived = now;
        r.condition = dds::text_of(m.condition_);
        r.action = bounded_text(m.action_, sizeof(m.action_));
        for (std::uint32_t i = 0; i < m.args_._length; ++i) r.args.push_back(bounded_text(m.args_._buffer[i], 64));
        r.post = m.post_;
        r.event_number = m.event_number_;
        r.max_bindings = m.max_bindings_;
        if (!queue_.push(r)) refuse_busy(r);
      });
  dds::take_each<sg_msgs_srv_dds__Watch_Request_>(
      ep_.watch_requests, [&](const sg_msgs_srv_dds__Watch_Request_& m, const dds_sample_info_t& info) {
        Request r;
        r.watch = true;
        r.header = dds::header_of(m);
        r.writer = info.publication_handle;
        r.arrived = now;
        r.operation = m.operation_;
        r.name = bounded_text(m.name_, sizeof(m.name_));
        r.condition = dds::text_of(m.condition_);
        if (!queue_.push(r)) refuse_busy(r);
      });
}

// rmw_cyclonedds's service waits up to 100 ms for the client's reply reader
// (rmw_send_response); sgd does not block: a request whose client cannot
// take the reply yet waits, up to a second, while others are answered.
bool ConditionService::ready(const Request& r) {
  if (ready_clients_.count(r.writer) != 0) return true;
  const dds_entity_t reader = r.watch ? ep_.watch_requests : ep_.check_requests;
  const dds_entity_t writer = r.watch ? ep_.watch_replies : ep_.check_replies;
  const dds::ClientPresence p = dds::client_presence(reader, writer, r.writer);
  if (p == dds::ClientPresence::kYes) ready_clients_.insert(r.writer);
  return p != dds::ClientPresence::kMaybe || Clock::now() - r.arrived > std::chrono::seconds(1);
}

void ConditionService::serve() {
  collect_measures();
  take_requests();
  std::vector<Request> still;
  for (Request& r : waiting_) {
    if (ready(r)) {
      r.watch ? answer_watch(r) : answer_check(r);
    } else {
      still.push_back(std::move(r));
    }
  }
  waiting_ = std::move(still);
  answer_queued(limits_.per_pass);
}

void ConditionService::serve_arrived(std::size_t max_answers) {
  take_requests();
  answer_queued(max_answers);
}

void ConditionService::answer_queued(std::size_t max_answers) {
  for (std::size_t n = 0; n < max_answers; ++n) {
    std::optional<Request> r = queue_.pop();
    if (!r) break;
    if (!ready(*r)) {
      if (waiting_.size() < limits_.queue_capacity) {
        waiting_.push_back(std::move(*r));
      } else {
        refuse_busy(*r);
      }
      continue;
    }
    r->watch ? answer_watch(*r) : answer_check(*r);
  }
}

void ConditionService::refuse_busy(const Request& r) {
  ++refused_busy_;
  const std::string error = "sgd is busy: " + std::to_string(queue_.size()) + " requests wait (at most " +
                            std::to_string(limits_.queue_capacity) + "); this one is refused, try again";
  if (r.watch) {
    sg_msgs_srv_dds__Watch_Response_ m{};
    dds::set_header(m, r.header);
    m.error_ = const_cast<char*>(error.c_str());
    m.run_id_ = run_id_;
    m.watches_ = static_cast<std::uint32_t>(watches_.size());
    m.capacity_ = static_cast<std::uint32_t>(watches_.capacity());
    dds_write(ep_.watch_replies, &m);
  } else {
    CheckReply reply;
    dds::set_header(reply.msg, r.header);
    reply.error = error;
    reply.msg.run_id_ = run_id_;
    reply.msg.oldest_event_number_ = history_.oldest();
    reply.msg.newest_event_number_ = history_.newest();
    dds_write(ep_.check_replies, &reply.fill());
  }
}

void ConditionService::answer_check(const Request& r) {
  ++answered_;
  Checked c;
  c.request = r;
  c.at = r.event_number == 0 ? history_.newest() : r.event_number;
  const std::uint32_t max = r.max_bindings == 0 ? 16 : std::min(r.max_bindings, kMaxBindings);
  // The graph at `at`: the kept one at the newest event, else a copy with
  // the newer events undone.
  std::optional<cond::Graph> older;
  const auto graph_at = [&](std::uint64_t n) -> const cond::Graph& {
    if (n == history_.newest()) return history_.graph();
    older.emplace(history_.graph_at(n));
    return *older;
  };
  if (c.at > history_.newest()) {
    c.error = "event " + std::to_string(c.at) + " has not happened yet: the newest is " +
              std::to_string(history_.newest());
  } else if (c.at < history_.oldest()) {
    c.error = "event " + std::to_string(c.at) + " is older than sgd keeps: the oldest it can answer at is " +
              std::to_string(history_.oldest()) + " (it keeps the last " + std::to_string(limits_.history_events) +
              " events)";
  } else if (!r.condition.empty() && !r.action.empty()) {
    c.error = "give a condition or an action, not both";
  } else if (!r.action.empty()) {
    const cond::Action* action = cell_.find_action(r.action);
    if (action == nullptr) {
      std::string known;
      for (const cond::Action& a : cell_.actions) known += (known.empty() ? "" : ", ") + a.name;
      c.error = "the cell has no action '" + io::printable(r.action) + "'" +
                (known.empty() ? " (it has none)" : " (it has: " + known + ")");
    } else {
      Expected<cond::Answer> a = cond::check_action(*action, r.post, r.args, graph_at(c.at), max);
      if (a) {
        c.answer = std::move(*a);
      } else {
        c.error = a.error().message;
      }
    }
  } else if (r.condition.empty()) {
    c.error = "give a condition, or an action by name";
  } else {
    cond::Problem problem;
    Expected<cond::Condition> cond = cond::parse_condition(r.condition, model_, &problem);
    if (!cond) {
      c.error = cond::describe(problem, r.condition, "the request");
    } else {
      c.answer = cond::evaluate(*cond, graph_at(c.at), max);
    }
  }
  if (c.answer && c.at == history_.newest() && ask_measures(c)) {
    measuring_.push_back(std::move(c));  // sent when its measures are in (collect_measures)
  } else {
    send_check(c);
  }
}

bool ConditionService::ask_measures(Checked& c) {
  if (measures_.requests == nullptr || c.answer->holds || measuring_.size() >= limits_.queue_capacity) return false;
  std::vector<cond::Answer::Reason>& reasons = c.answer->reasons;
  if (reasons.size() > kMaxReasons) reasons.resize(kMaxReasons);
  c.tags.assign(reasons.size(), 0);
  bool asked = false;
  const cond::Graph& graph = history_.graph();
  for (std::size_t i = 0; i < reasons.size(); ++i) {
    cond::Answer::Reason& reason = reasons[i];
    const std::optional<std::uint32_t> s = graph.find(reason.subject), o = graph.find(reason.object);
    if (!s || !o) continue;  // an object the graph does not hold: the answer's warnings say so
    if (auto no = cond::unadmitted(model_, reason, graph.type(*s), graph.type(*o))) {
      reason.why = std::move(*no);
      continue;
    }
    if (!explains(model_, reason.relation)) continue;
    MeasureRequest q;
    q.tag = next_tag_++;
    q.relation = reason.relation;
    std::memcpy(q.subject.data(), reason.subject.data(), std::min(reason.subject.size(), kMaxIdLength));
    std::memcpy(q.object.data(), reason.object.data(), std::min(reason.object.size(), kMaxIdLength));
    if (!measures_.requests->push(q)) break;  // full: the rest go without their measures
    c.tags[i] = q.tag;
    asked = true;
  }
  c.deadline = Clock::now() + measures_.patience;
  return asked;
}

void ConditionService::collect_measures() {
  if (measures_.replies == nullptr) return;
  MeasureReply m;
  while (measures_.replies->pop(m)) {
    for (Checked& c : measuring_) {
      const auto t = std::find(c.tags.begin(), c.tags.end(), m.tag);
      if (t == c.tags.end()) continue;
      cond::Answer::Reason& reason = c.answer->reasons[static_cast<std::size_t>(t - c.tags.begin())];
      if (m.measured) reason.why = cond::reason_text(reason, m.measures);
      *t = 0;
      break;
    }
  }
  // Sent when all its measures are in, or at its deadline with those that
  // are (a cycle thread that stalls delays no reply past it).
  const auto now = Clock::now();
  std::vector<Checked> still;
  for (Checked& c : measuring_) {
    const bool done = std::all_of(c.tags.begin(), c.tags.end(), [](std::uint64_t t) { return t == 0; });
    if (done || now >= c.deadline) {
      send_check(c);
    } else {
      still.push_back(std::move(c));
    }
  }
  measuring_ = std::move(still);
}

void ConditionService::send_check(const Checked& c) {
  CheckReply reply;
  dds::set_header(reply.msg, c.request.header);
  reply.msg.run_id_ = run_id_;
  reply.msg.oldest_event_number_ = history_.oldest();
  reply.msg.newest_event_number_ = history_.newest();
  reply.error = c.error;
  if (c.answer) {
    const cond::Answer& answer = *c.answer;
    reply.msg.understood_ = true;
    reply.msg.holds_ = answer.holds;
    reply.msg.event_number_ = c.at;
    reply.msg.stamp_ = dds::clamped_stamp(history_.stamp_ns(c.at));
    CheckReply::ids(answer.variables, reply.variables, kMaxVariables);
    for (const auto& b : answer.bindings) {
      auto& v = reply.binding_values.emplace_back();
      CheckReply::ids(b, v, kMaxVariables);
    }
    reply.msg.binding_count_ = answer.binding_count;
    CheckReply::ids(answer.nearest, reply.nearest, kMaxVariables);
    for (const auto& l : answer.literals) {
      reply.literal_texts.push_back(l.text);
      reply.literal_holds.push_back(l.holds);
    }
    reply.missing = answer.missing;
    reply.present = answer.present;
    reply.warnings = answer.warnings;
    for (const auto& r : answer.reasons) {
      if (r.why.empty() || reply.reasons.size() == kMaxReasons) continue;
      reply.reasons.push_back({r.atom, r.must_hold, r.why});
    }
    reply.explanation = cond::explain(answer);
  }
  dds_write(ep_.check_replies, &reply.fill());
}

void ConditionService::answer_watch(const Request& r) {
  ++answered_;
  sg_msgs_srv_dds__Watch_Response_ m{};
  dds::set_header(m, r.header);
  m.run_id_ = run_id_;
  m.event_number_ = history_.newest();
  std::string error;
  std::vector<std::uint32_t> flipped;
  auto find = [&](std::string_view name) -> std::optional<std::uint32_t> {
    for (const auto& [id, info] : watch_info_) {
      if (watches_.name(id) == name) return id;
    }
    return std::nullopt;
  };
  if (r.name.empty() || !printable_utf8(r.name)) {
    error = "a watch needs a name of printable characters";
  } else if (r.operation == sg_msgs_srv_dds__Watch_Request_Constants_ADD_) {
    cond::Problem problem;
    Expected<cond::Condition> c = cond::parse_condition(r.condition, model_, &problem);
    if (!c) {
      error = cond::describe(problem, r.condition, "watch '" + r.name + "'");
    } else if (Expected<std::uint32_t> id = add_watch(r.name, std::move(*c), false, r.writer, flipped); !id) {
      error = id.error().message;
    } else {
      m.accepted_ = true;
      m.holds_ = watches_.holds(*id);
      publish_conditions(flipped, {r.name}, {});
    }
  } else if (r.operation == sg_msgs_srv_dds__Watch_Request_Constants_REMOVE_) {
    const std::optional<std::uint32_t> id = find(r.name);
    if (!id) {
      error = "the cell has no watch '" + r.name + "'";
    } else if (watch_info_[*id].from_config) {
      error = "watch '" + r.name + "' is the cell config's; a client cannot remove it";
    } else {
      watches_.remove(*id);
      watch_info_.erase(*id);
      m.accepted_ = true;
      publish_conditions({}, {}, {r.name});
    }
  } else {
    error = "operation " + std::to_string(r.operation) + " is neither ADD (0) nor REMOVE (1)";
  }
  m.error_ = error.data();
  m.watches_ = static_cast<std::uint32_t>(watches_.size());
  m.capacity_ = static_cast<std::uint32_t>(watches_.capacity());
  dds_write(ep_.watch_replies, &m);
}

void ConditionService::forget_gone_clients() {
  std::vector<std::string> removed;
  for (auto it = watch_info_.begin(); it != watch_info_.end();) {
    if (!it->second.from_config && !dds::publication_matched(ep_.watch_requests, it->second.owner)) {
      removed.push_back(watches_.name(it->first));
      watches_.remove(it->first);
      it = watch_info_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto it = ready_clients_.begin(); it != ready_clients_.end();) {
    if (!dds::publication_matched(ep_.check_requests, *it) && !dds::publication_matched(ep_.watch_requests, *it)) {
      it = ready_clients_.erase(it);
    } else {
      ++it;
    }
  }
  if (!removed.empty()) publish_conditions({}, {}, removed);
}

}  // namespace sg::service
