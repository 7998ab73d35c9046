#include "web_cell.hpp"

#include <algorithm>
#include <set>

#include "graph_dot.hpp"
#include "sg/client.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/graph_subscriber.hpp"
#include "sg/io/time_text.hpp"
#include "status_json.hpp"

namespace sg::tools {
namespace {

using Clock = std::chrono::steady_clock;
// sgd writes its status once a second: three missed, and it is gone.
constexpr std::chrono::seconds kGoneAfter(3);
// At most this many events in one update of the page's stream.
constexpr std::size_t kUpdateEvents = 500;

nlohmann::json triplets(const std::vector<io::NamedTriplet>& list) {
  nlohmann::json out = nlohmann::json::array();
  for (const io::NamedTriplet& t : list) out.push_back({t.subject, t.relation, t.object});
  return out;
}

nlohmann::json time_json(std::int64_t ns) { return nlohmann::json::parse(io::format_time_json(ns)); }

std::string text(std::string_view s) { return std::string(s); }

}  // namespace

struct WebCell::Dds {
  dds::Participant participant;
  dds::GraphSubscriber graph;
  dds_entity_t conditions, status;
};

WebCell::WebCell(WebCellOptions options) : options_(std::move(options)) {}

WebCell::~WebCell() { stop(); }

bool WebCell::start(std::string& why) {
  Expected<dds::Participant> p = dds::Participant::create(options_.dds_config, options_.cell);
  if (!p) {
    why = p.error().message;
    return false;
  }
  Expected<dds::GraphSubscriber> g = dds::GraphSubscriber::create(*p);
  Expected<dds_entity_t> c = p->reader(dds::Topic::kConditions), s = p->reader(dds::Topic::kStatus);
  if (!g || !c || !s) {
    why = !g ? g.error().message : !c ? c.error().message : s.error().message;
    return false;
  }
  dds_ = std::make_unique<Dds>(Dds{std::move(*p), std::move(*g), *c, *s});
  follower_ = std::thread([this] { follow(); });
  explainer_ = std::thread([this] { explain(); });
  return true;
}

void WebCell::stop() {
  stopping_ = true;
  explain_cv_.notify_all();
  changed_cv_.notify_all();
  if (follower_.joinable()) follower_.join();
  if (explainer_.joinable()) explainer_.join();
}

void WebCell::changed(unsigned sections) {
  ++version_;
  for (unsigned i = 0; i < 5; ++i) {
    if ((sections & (1u << i)) != 0) section_version_[i] = version_;
  }
  changed_cv_.notify_all();
}

std::uint64_t WebCell::wait_for_change(std::uint64_t seen, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_cv_.wait_for(lock, timeout, [&] { return version_ > seen || stopping_; });
  return version_;
}

void WebCell::redraw() {
  std::vector<io::NamedTriplet> graph;
  DotStyle style;
  std::string title;
  std::uint64_t at = 0;
  {
    const std::lock_guard lock(mutex_);
    graph = graph_;
    for (const auto* list : {&last_added_, &last_removed_}) {
      for (const io::NamedTriplet& t : *list) {
        style.changed_objects.insert(t.subject);
        style.changed_objects.insert(t.object);
      }
    }
    style.changed_triplets.insert(last_added_.begin(), last_added_.end());
    style.stack_relation = options_.stack_relation;
    title = options_.cell + ": event " + std::to_string(event_number_) + ", t=" + io::format_time_text(stamp_ns_) +
            ", " + std::to_string(graph_.size()) + (graph_.size() == 1 ? " triplet" : " triplets");
    at = section_version_[0];
  }
  const Expected<std::string> svg = svg_of(to_dot(title, graph, style));
  const std::lock_guard lock(mutex_);
  if (section_version_[0] != at) return;  // the graph moved on: drawn again next
  svg_ = svg ? *svg : std::string();
  svg_error_ = svg ? std::string() : svg.error().message;
  changed(kGraph);
}

void WebCell::follow() {
  bool drawn = true;
  while (!stopping_) {
    const std::vector<dds::GraphFollower::Record> records = dds_->graph.poll(std::chrono::milliseconds(50));
    {
      const std::lock_guard lock(mutex_);
      unsigned sections = 0;
      for (const dds::GraphFollower::Record& r : records) {
        if (r.kind == dds::GraphFollower::Record::Kind::kGraph) {
          // The whole graph (the first, after a gap, or of a new run of
          // sgd); its change is what it changes against the graph shown.
          graph_ = r.triplets;
          graph_seen_ = true;
        } else {
          for (const io::NamedTriplet& t : r.removed) graph_.erase(std::remove(graph_.begin(), graph_.end(), t), graph_.end());
          graph_.insert(graph_.end(), r.added.begin(), r.added.end());
          events_.push_back({++events_total_, r.run_id, r.event_number, r.cycle, r.stamp_ns, r.added, r.removed});
          while (events_.size() > options_.timeline) events_.pop_front();
          sections |= kEvents;
        }
        last_added_ = r.added;
        last_removed_ = r.removed;
        run_id_ = r.run_id;
        cycle_ = r.cycle;
        event_number_ = r.event_number;
        stamp_ns_ = r.stamp_ns;
        sections |= kGraph;
      }
      dds::take_each<sg_msgs_msg_dds__Conditions_>(dds_->conditions, [&](const sg_msgs_msg_dds__Conditions_& m) {
        std::vector<Watch> next;
        for (std::uint32_t i = 0; i < m.watches_._length; ++i) {
          const sg_msgs_msg_dds__WatchState_& w = m.watches_._buffer[i];
          Watch x{text(bounded(w.name_)), text(dds::text_of(w.condition_)),
                  w.origin_ == sg_msgs_msg_dds__WatchState_Constants_ORIGIN_CONFIG_ ? "config" : "client", w.holds_,
                  w.since_event_number_, "", std::nullopt};
          // Why it does not hold stays while its truth does.
          const auto old = std::find_if(watches_.begin(), watches_.end(), [&](const Watch& o) { return o.name == x.name; });
          if (old != watches_.end() && old->condition == x.condition && old->holds == x.holds && old->since == x.since) {
            x.explanation = old->explanation;
            x.asked_since = old->asked_since;
          }
          next.push_back(std::move(x));
        }
        watches_ = std::move(next);
        conditions_event_ = m.event_number_;
        sections |= kConditions;
      });
      dds::take_each<sg_msgs_msg_dds__Status_>(dds_->status, [&](const sg_msgs_msg_dds__Status_& s) {
        status_ = tools::status_json(options_.cell, s);
        status_at_ = Clock::now();
        sections |= kStatus;
      });
      const bool connected = status_at_ && Clock::now() - *status_at_ < kGoneAfter;
      if (connected != connected_) {
        connected_ = connected;
        sections |= kConnection;
      }
      if ((sections & kConditions) != 0) explain_cv_.notify_all();
      if ((sections & kGraph) != 0) drawn = false;
      // The graph is drawn before its change is told, so the page gets the
      // picture with it: its own sections wait for redraw().
      if ((sections & ~static_cast<unsigned>(kGraph)) != 0) changed(sections & ~static_cast<unsigned>(kGraph));
    }
    if (!drawn) {
      drawn = true;
      redraw();
    }
  }
}

void WebCell::explain() {
  std::unique_ptr<Client> client;
  std::string client_error;
  try {
    client = std::make_unique<Client>(options_.cell, options_.dds_config);
  } catch (const ClientError& e) {
    client_error = e.what();
  }
  while (!stopping_) {
    std::string name, condition;
    std::uint64_t since = 0;
    {
      std::unique_lock lock(mutex_);
      const auto due = [&] {
        return std::find_if(watches_.begin(), watches_.end(),
                            [](const Watch& w) { return !w.holds && w.asked_since != w.since; });
      };
      explain_cv_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_ || due() != watches_.end(); });
      const auto w = due();
      if (stopping_ || w == watches_.end()) continue;
      w->asked_since = w->since;
      name = w->name;
      condition = w->condition;
      since = w->since;
    }
    std::string why;
    if (!client) {
      why = "cannot ask sgd why: " + client_error;
    } else {
      try {
        const Answer a = client->check(condition);
        why = a.understood ? (a.holds ? "holds again at event " + std::to_string(a.event_number) : a.explanation) : a.error;
      } catch (const ClientError& e) {
        why = std::string("cannot ask sgd why: ") + e.what();
      }
    }
    const std::lock_guard lock(mutex_);
    for (Watch& w : watches_) {
      if (w.name == name && w.since == since && !w.holds) {
        w.explanation = why;
        changed(kConditions);
      }
    }
  }
}

nlohmann::json WebCell::graph_json(bool with_svg) const {
  const std::lock_guard lock(mutex_);
  nlohmann::json j = {{"cell", options_.cell},
                      {"seen", graph_seen_},
                      {"run_id", run_id_},
                      {"cycle", cycle_},
                      {"event_number", event_number_},
                      {"t", time_json(stamp_ns_)},
                      {"triplets", triplets(graph_)},
                      {"changed", {{"added", triplets(last_added_)}, {"removed", triplets(last_removed_)}}}};
  if (with_svg) j["svg"] = svg_;
  if (!svg_error_.empty()) j["svg_error"] = svg_error_;
  return j;
}

std::string WebCell::svg() const {
  const std::lock_guard lock(mutex_);
  return svg_;
}

nlohmann::json WebCell::events_json(std::uint64_t since, std::size_t limit, const std::string& object,
                                    const std::string& relation) const {
  const std::lock_guard lock(mutex_);
  const auto matches = [&](const io::NamedTriplet& t) {
    return (object.empty() || t.subject == object || t.object == object) && (relation.empty() || t.relation == relation);
  };
  nlohmann::json list = nlohmann::json::array();
  for (const Event& e : events_) {
    if (e.seq <= since) continue;
    if (!object.empty() || !relation.empty()) {
      if (std::none_of(e.added.begin(), e.added.end(), matches) &&
          std::none_of(e.removed.begin(), e.removed.end(), matches)) {
        continue;
      }
    }
    list.push_back({{"seq", e.seq},
                    {"run_id", e.run_id},
                    {"event_number", e.number},
                    {"cycle", e.cycle},
                    {"t", time_json(e.stamp_ns)},
                    {"added", triplets(e.added)},
                    {"removed", triplets(e.removed)}});
  }
  if (list.size() > limit) list.erase(list.begin(), list.end() - static_cast<std::ptrdiff_t>(limit));
  return {{"cell", options_.cell}, {"total", events_total_}, {"kept", events_.size()}, {"events", std::move(list)}};
}

nlohmann::json WebCell::conditions_json() const {
  const std::lock_guard lock(mutex_);
  nlohmann::json list = nlohmann::json::array();
  for (const Watch& w : watches_) {
    nlohmann::json j = {{"name", w.name}, {"condition", w.condition}, {"holds", w.holds},
                        {"since_event_number", w.since}, {"origin", w.origin}};
    if (!w.holds) j["explanation"] = w.explanation;
    list.push_back(std::move(j));
  }
  return {{"cell", options_.cell}, {"event_number", conditions_event_}, {"watches", std::move(list)}};
}

nlohmann::json WebCell::status_json() const {
  const std::lock_guard lock(mutex_);
  nlohmann::json j = status_.is_null() ? nlohmann::json::object() : status_;
  j["cell"] = options_.cell;
  j["age_s"] = status_at_ ? nlohmann::json(std::chrono::duration<double>(Clock::now() - *status_at_).count())
                          : nlohmann::json();
  return j;
}

nlohmann::json WebCell::connection_json() const {
  const std::lock_guard lock(mutex_);
  return {{"cell", options_.cell},
          {"connected", connected_},
          {"graph_seen", graph_seen_},
          {"status_age_s", status_at_ ? nlohmann::json(std::chrono::duration<double>(Clock::now() - *status_at_).count())
                                      : nlohmann::json()}};
}

std::uint64_t WebCell::update_json(std::uint64_t since, std::uint64_t& events_after, nlohmann::json& out) const {
  std::uint64_t version = 0;
  unsigned due = 0;
  {
    const std::lock_guard lock(mutex_);
    version = version_;
    for (unsigned i = 0; i < 5; ++i) {
      if (since == 0 || section_version_[i] > since) due |= 1u << i;
    }
  }
  out = {{"version", version}};
  if ((due & kGraph) != 0) out["graph"] = graph_json(true);
  if ((due & kEvents) != 0) {
    nlohmann::json events = events_json(events_after, kUpdateEvents, "", "");
    if (!events["events"].empty()) events_after = events["events"].back()["seq"].get<std::uint64_t>();
    out["events"] = std::move(events);
  }
  if ((due & kConditions) != 0) out["conditions"] = conditions_json();
  if ((due & kStatus) != 0) out["status"] = status_json();
  if ((due & kConnection) != 0) out["connection"] = connection_json();
  return version;
}

}  // namespace sg::tools
