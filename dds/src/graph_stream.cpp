#include "sg/dds/graph_stream.hpp"

#include <algorithm>

namespace sg::dds {

std::optional<GraphEvent> GraphPublisher::end_cycle(std::uint64_t cycle, std::int64_t stamp_ns,
                                                    std::vector<io::NamedTriplet> added,
                                                    std::vector<io::NamedTriplet> removed) {
  cycle_ = cycle;
  stamp_ns_ = stamp_ns;
  snapshot_due_ = true;
  if (rebuilding_) {  // the whole graph again, after a reset: the snapshot tells all
    rebuilding_ = false;
    return std::nullopt;
  }
  return GraphEvent{run_id_, ++event_number_, cycle, stamp_ns, std::move(added), std::move(removed)};
}

void GraphPublisher::reset() {
  ++event_number_;  // never sent: a gap
  rebuilding_ = true;
  snapshot_due_ = true;
}

GraphSnapshot GraphPublisher::snapshot(std::vector<io::NamedTriplet> graph) {
  snapshot_due_ = false;
  return GraphSnapshot{run_id_, cycle_, event_number_, stamp_ns_, std::move(graph)};
}

GraphFollower::Run& GraphFollower::run_of(std::uint64_t run_id) {
  auto [it, fresh] = runs_.try_emplace(run_id);
  if (fresh) it->second.arrival = ++arrivals_;
  return it->second;
}

void GraphFollower::take(GraphSnapshot s, WriterId writer, Clock::time_point) {
  Run& run = run_of(s.run_id);
  // Snapshots of one run only grow in event number; an older one that
  // arrives late is no news.
  if (run.latest && run.latest->event_number > s.event_number) return;
  run.writer = writer;
  run.latest = std::move(s);
}

void GraphFollower::take(GraphEvent e, WriterId, Clock::time_point) {
  if (started_ && e.run_id == following_ && e.event_number <= shown_up_to_) return;  // shown already
  if (std::find(finished_.begin(), finished_.end(), e.run_id) != finished_.end()) return;
  Run& run = run_of(e.run_id);
  if (run.pending.size() >= kMaxPending) run.pending.erase(run.pending.begin());
  run.pending[e.event_number] = std::move(e);
}

void GraphFollower::show_snapshot(Run& run, std::uint64_t run_id, Record::Why why, std::vector<Record>& out,
                                  Clock::time_point) {
  const GraphSnapshot& s = *run.latest;
  Record r;
  r.kind = Record::Kind::kGraph;
  r.why = why;
  r.run_id = run_id;
  r.cycle = s.cycle;
  r.event_number = s.event_number;
  r.stamp_ns = s.stamp_ns;
  r.triplets = s.triplets;
  std::set<io::NamedTriplet> graph(s.triplets.begin(), s.triplets.end());
  if (started_) {
    // What the whole graph changes against the one the records left.
    for (const io::NamedTriplet& t : s.triplets) {
      if (graph_.count(t) == 0) r.added.push_back(t);
    }
    for (const io::NamedTriplet& t : graph_) {
      if (graph.count(t) == 0) r.removed.push_back(t);
    }
  }
  graph_ = std::move(graph);
  following_ = run_id;
  started_ = true;
  shown_up_to_ = s.event_number;
  run.pending.erase(run.pending.begin(), run.pending.upper_bound(shown_up_to_));
  gap_since_.reset();
  out.push_back(std::move(r));
}

void GraphFollower::show_events(Run& run, std::vector<Record>& out, Clock::time_point) {
  while (!run.pending.empty() && run.pending.begin()->first <= shown_up_to_) run.pending.erase(run.pending.begin());
  while (!run.pending.empty() && run.pending.begin()->first == shown_up_to_ + 1) {
    GraphEvent& e = run.pending.begin()->second;
    for (const auto& t : e.removed) graph_.erase(t);
    for (const auto& t : e.added) graph_.insert(t);
    Record r;
    r.kind = Record::Kind::kChanges;
    r.run_id = e.run_id;
    r.cycle = e.cycle;
    r.event_number = e.event_number;
    r.stamp_ns = e.stamp_ns;
    r.added = std::move(e.added);
    r.removed = std::move(e.removed);
    out.push_back(std::move(r));
    ++shown_up_to_;
    run.pending.erase(run.pending.begin());
    gap_since_.reset();
  }
}

// A gap (events lost, or skipped by sgd after a reset): heal from the
// snapshot once it covers the missing events and they had a moment to
// come; if it never covers them, after kGapWait anyway.
void GraphFollower::heal_gap(Run& run, std::uint64_t run_id, std::vector<Record>& out, Clock::time_point now) {
  const bool snapshot_ahead = run.latest && run.latest->event_number > shown_up_to_;
  if (run.pending.empty() && !snapshot_ahead) return;
  if (!gap_since_) gap_since_ = now;
  const bool covered = snapshot_ahead && (run.pending.empty() || run.latest->event_number + 1 >= run.pending.begin()->first);
  const auto waited = now - *gap_since_;
  if (snapshot_ahead && ((covered && waited >= kCoveredGapWait) || waited >= kGapWait)) {
    show_snapshot(run, run_id, Record::Why::kGap, out, now);
    show_events(run, out, now);  // what came after the snapshot
  }
}

std::vector<GraphFollower::Record> GraphFollower::poll(Clock::time_point now,
                                                       const std::function<bool(WriterId)>& alive) {
  std::vector<Record> out;
  if (!started_) {
    // The run to follow: the first seen whose writer is alive; if none is,
    // the last seen (the graph its sgd left is still the cell's last word).
    std::uint64_t pick = 0, pick_arrival = 0;
    bool pick_alive = false;
    for (const auto& [id, run] : runs_) {
      if (!run.latest) continue;
      const bool live = alive(run.writer);
      const bool better = pick == 0 || (live && !pick_alive) ||
                          (live == pick_alive && (live ? run.arrival < pick_arrival : run.arrival > pick_arrival));
      if (better) {
        pick = id;
        pick_arrival = run.arrival;
        pick_alive = live;
      }
    }
    if (pick == 0) return out;
    show_snapshot(runs_[pick], pick, Record::Why::kFirst, out, now);
  } else {
    // A new run is followed once the followed one's writer is gone: the
    // newest run seen (a restarted sgd).
    Run& current = runs_[following_];
    std::uint64_t newest = 0, newest_arrival = 0;
    for (const auto& [id, run] : runs_) {
      if (id == following_ || !run.latest) continue;
      if (run.arrival > newest_arrival) {
        newest = id;
        newest_arrival = run.arrival;
      }
    }
    if (newest != 0) {
      if (alive(current.writer)) {
        other_runs_.insert(newest);
      } else {
        const std::uint64_t old = following_;
        show_snapshot(runs_[newest], newest, Record::Why::kNewRun, out, now);
        runs_.erase(old);
        finished_.push_back(old);
      }
    }
  }
  Run& run = runs_[following_];
  show_events(run, out, now);
  heal_gap(run, following_, out, now);
  // Runs that are neither followed nor alive are over: forget them.
  for (auto it = runs_.begin(); it != runs_.end();) {
    const bool drop = it->first != following_ && it->second.latest && !alive(it->second.writer);
    if (drop) {
      finished_.push_back(it->first);
      if (finished_.size() > 16) finished_.erase(finished_.begin());
    }
    it = drop ? runs_.erase(it) : std::next(it);
  }
  return out;
}

}  // namespace sg::dds
