#include "sg/demonstration/segment.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <tuple>
#include <utility>

namespace sg::demo {
namespace {

void apply(Graph& g, const GraphEvent& e) {
  for (const NamedTriplet& t : e.removed) g.erase(t);
  for (const NamedTriplet& t : e.added) g.insert(t);
}

// The holding(gripper, object) the event adds, if any.
const NamedTriplet* starts_holding(const GraphEvent& e, const std::string& holding) {
  for (const NamedTriplet& t : e.added) {
    if (t.relation == holding) return &t;
  }
  return nullptr;
}

bool holds_anything(const Graph& g, const std::string& holding, const std::string& gripper) {
  return std::any_of(g.begin(), g.end(), [&](const NamedTriplet& t) { return t.relation == holding && t.subject == gripper; });
}

}  // namespace

std::string atom_text(const NamedTriplet& t) {
  return t.subject == t.object ? t.relation + "(" + t.subject + ")"
                               : t.relation + "(" + t.subject + ", " + t.object + ")";
}

std::vector<GraphEvent> drop_flicker(std::span<const GraphEvent> events, std::int64_t flicker_ns, std::size_t& dropped) {
  // Each triplet's changes in time order: (event, added?).
  std::map<NamedTriplet, std::vector<std::pair<std::size_t, bool>>> changes;
  for (std::size_t i = 0; i < events.size(); ++i) {
    for (const NamedTriplet& t : events[i].added) changes[t].emplace_back(i, true);
    for (const NamedTriplet& t : events[i].removed) changes[t].emplace_back(i, false);
  }
  std::set<std::tuple<std::size_t, bool, NamedTriplet>> drop;
  for (const auto& [t, list] : changes) {
    for (std::size_t k = 0; k + 1 < list.size();) {
      const auto [i, added] = list[k];
      const auto [j, added_next] = list[k + 1];
      if (added != added_next && events[j].t_ns - events[i].t_ns < flicker_ns) {
        drop.emplace(i, added, t);
        drop.emplace(j, added_next, t);
        k += 2;
      } else {
        ++k;
      }
    }
  }
  dropped = drop.size();
  std::vector<GraphEvent> out;
  for (std::size_t i = 0; i < events.size(); ++i) {
    GraphEvent e{events[i].t_ns, {}, {}};
    for (const NamedTriplet& t : events[i].added) {
      if (drop.count({i, true, t}) == 0) e.added.push_back(t);
    }
    for (const NamedTriplet& t : events[i].removed) {
      if (drop.count({i, false, t}) == 0) e.removed.push_back(t);
    }
    if (!e.added.empty() || !e.removed.empty()) out.push_back(std::move(e));
  }
  return out;
}

Segmenter::Segmenter(SegmentOptions options) : options_(std::move(options)) {}

void Segmenter::start_from(Graph graph) {
  graph_ = std::move(graph);
  initial_ = graph_;
  initial_done_ = true;
}

void Segmenter::add(GraphEvent event) { pending_.push_back({std::move(event), {}}); }

// The oldest pending event, less its changes undone within the flicker
// time: each change not already undone is paired with the next change of
// the same triplet (in this event or a later one, all of which have come:
// the flicker time has passed) when that undoes it in time, as
// drop_flicker() pairs them.
void Segmenter::take_oldest() {
  Pending p = std::move(pending_.front());
  pending_.pop_front();
  GraphEvent e{p.event.t_ns, {}, {}};
  const auto undone = [&](bool added, const NamedTriplet& t) {
    if (p.dropped.count({added, t}) != 0) return true;
    // The next change of t: later in this event (a remove after an add),
    // else in the first later event that changes it.
    if (added && std::find(p.event.removed.begin(), p.event.removed.end(), t) != p.event.removed.end()) {
      if (options_.flicker_ns > 0) {
        p.dropped.insert({false, t});
        flicker_dropped_ += 2;
        return true;
      }
      return false;
    }
    for (Pending& later : pending_) {
      const bool adds = std::find(later.event.added.begin(), later.event.added.end(), t) != later.event.added.end();
      const bool removes = std::find(later.event.removed.begin(), later.event.removed.end(), t) != later.event.removed.end();
      if (!adds && !removes) continue;
      // Within an event an add comes before a remove (drop_flicker's order).
      const bool opposite = added ? !adds && removes : adds;
      if (opposite && later.event.t_ns - p.event.t_ns < options_.flicker_ns) {
        later.dropped.insert({!added, t});
        flicker_dropped_ += 2;
        return true;
      }
      return false;
    }
    return false;
  };
  for (const NamedTriplet& t : p.event.added) {
    if (!undone(true, t)) e.added.push_back(t);
  }
  for (const NamedTriplet& t : p.event.removed) {
    if (!undone(false, t)) e.removed.push_back(t);
  }
  if (!e.added.empty() || !e.removed.empty()) take(e, ready_);
}

Action Segmenter::close() {
  Open open = std::move(*open_);
  open_.reset();
  holding_now_ = false;
  Action a = std::move(open.action);
  a.end_ns = open.last_change_ns;
  a.after = graph_;
  a.objects.assign(open.objects.begin(), open.objects.end());
  const auto ours = [&](const NamedTriplet& t) { return open.objects.count(t.subject) != 0 && open.objects.count(t.object) != 0; };
  for (const NamedTriplet& t : a.after) {
    if (a.before.count(t) == 0 && ours(t)) a.added.push_back(t);
  }
  for (const NamedTriplet& t : a.before) {
    if (a.after.count(t) == 0 && ours(t)) a.deleted.push_back(t);
  }
  return a;
}

void Segmenter::take(const GraphEvent& e, std::vector<Action>& out) {
  ++taken_;
  for (const NamedTriplet& t : e.added) {
    if (t.relation == options_.holding) options_.grippers.insert(t.subject);
  }
  const NamedTriplet* held = starts_holding(e, options_.holding);
  if (!initial_done_) {
    // The first burst: the graph coming up, until it settles (or a gripper
    // starts holding: that is an action already).
    if (initial_events_ == 0 || (e.t_ns - last_event_ns_ < options_.settle_ns && held == nullptr)) {
      apply(graph_, e);
      ++initial_events_;
      last_event_ns_ = e.t_ns;
      return;
    }
    initial_ = graph_;
    initial_done_ = true;
  }
  last_event_ns_ = e.t_ns;
  if (open_ && !holding_now_ && e.t_ns - open_->last_change_ns >= options_.settle_ns) out.push_back(close());
  if (!open_ && (held != nullptr || options_.grippers.empty())) {
    open_.emplace();
    open_->action.start_ns = e.t_ns;
    open_->action.before = graph_;
    if (held != nullptr) {
      open_->action.gripper = held->subject;
      open_->action.held = held->object;
      open_->objects.insert(held->object);
    }
  }
  apply(graph_, e);
  if (open_) {
    for (const auto* list : {&e.added, &e.removed}) {
      for (const NamedTriplet& t : *list) {
        for (const std::string* id : {&t.subject, &t.object}) {
          if (options_.grippers.count(*id) == 0) open_->objects.insert(*id);
        }
      }
    }
    open_->last_change_ns = e.t_ns;
    holding_now_ = !open_->action.gripper.empty() && holds_anything(graph_, options_.holding, open_->action.gripper);
  }
}

std::vector<Action> Segmenter::advance(std::int64_t now_ns) {
  // Every event at least the flicker time old is final.
  while (!pending_.empty() && pending_.front().event.t_ns <= now_ns - options_.flicker_ns) take_oldest();
  // No event to come can be earlier than now less the flicker time: an
  // action settled by then is over.
  if (open_ && !holding_now_ && now_ns - options_.flicker_ns - open_->last_change_ns >= options_.settle_ns) {
    ready_.push_back(close());
  }
  if (!initial_done_ && initial_events_ > 0 && now_ns - options_.flicker_ns - last_event_ns_ >= options_.settle_ns) {
    initial_ = graph_;
    initial_done_ = true;
  }
  return std::exchange(ready_, {});
}

std::vector<Action> Segmenter::finish() {
  while (!pending_.empty()) take_oldest();
  if (open_) ready_.push_back(close());
  return std::exchange(ready_, {});
}

Segmentation segment(std::span<const GraphEvent> raw, const SegmentOptions& options) {
  Segmentation s;
  const std::vector<GraphEvent> events = drop_flicker(raw, options.flicker_ns, s.flicker_dropped);
  // The grippers of the whole stream, known from the start.
  SegmentOptions cut_options = options;
  for (const GraphEvent& e : events) {
    for (const NamedTriplet& t : e.added) {
      if (t.relation == options.holding) cut_options.grippers.insert(t.subject);
    }
  }
  cut_options.flicker_ns = 0;  // dropped already
  Segmenter cut(cut_options);
  for (const GraphEvent& e : events) {
    cut.add(e);
    for (Action& a : cut.advance(e.t_ns)) s.actions.push_back(std::move(a));
  }
  for (Action& a : cut.finish()) s.actions.push_back(std::move(a));
  s.initial = cut.initial();
  return s;
}

}  // namespace sg::demo
