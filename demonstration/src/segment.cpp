#include "sg/demonstration/segment.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <tuple>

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

// What an open action has gathered so far.
struct Open {
  Action action;
  std::set<std::string> objects;
  std::int64_t last_change_ns = 0;
};

Action close(Open open, const Graph& after) {
  Action a = std::move(open.action);
  a.end_ns = open.last_change_ns;
  a.after = after;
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

void touch(Open& open, const GraphEvent& e, const std::set<std::string>& grippers) {
  for (const auto* list : {&e.added, &e.removed}) {
    for (const NamedTriplet& t : *list) {
      for (const std::string* id : {&t.subject, &t.object}) {
        if (grippers.count(*id) == 0) open.objects.insert(*id);
      }
    }
  }
  open.last_change_ns = e.t_ns;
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

Segmentation segment(std::span<const GraphEvent> raw, const SegmentOptions& options) {
  Segmentation s;
  const std::vector<GraphEvent> events = drop_flicker(raw, options.flicker_ns, s.flicker_dropped);
  std::set<std::string> grippers;
  for (const GraphEvent& e : events) {
    for (const NamedTriplet& t : e.added) {
      if (t.relation == options.holding) grippers.insert(t.subject);
    }
  }
  Graph g;
  // The first burst: the graph coming up, until it settles (or a gripper
  // starts holding: that is an action already).
  std::size_t i = 0;
  while (i < events.size() && (i == 0 || events[i].t_ns - events[i - 1].t_ns < options.settle_ns) &&
         !(i > 0 && starts_holding(events[i], options.holding) != nullptr)) {
    apply(g, events[i]);
    ++i;
  }
  s.initial = g;

  std::optional<Open> open;
  bool holding_now = false;
  for (; i < events.size(); ++i) {
    const GraphEvent& e = events[i];
    if (open && !holding_now && e.t_ns - open->last_change_ns >= options.settle_ns) {
      s.actions.push_back(close(std::move(*open), g));
      open.reset();
    }
    if (!open) {
      const NamedTriplet* held = starts_holding(e, options.holding);
      if (held != nullptr || grippers.empty()) {
        open.emplace();
        open->action.start_ns = e.t_ns;
        open->action.before = g;
        if (held != nullptr) {
          open->action.gripper = held->subject;
          open->action.held = held->object;
          open->objects.insert(held->object);
        }
      }
    }
    apply(g, e);
    if (open) {
      touch(*open, e, grippers);
      holding_now = !open->action.gripper.empty() && holds_anything(g, options.holding, open->action.gripper);
    }
  }
  if (open) s.actions.push_back(close(std::move(*open), g));
  return s;
}

}  // namespace sg::demo
