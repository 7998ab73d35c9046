// sgd's condition checks and watches (docs/DDS.md "Conditions and watches"),
// on the I/O thread, never on the cycle thread: the check service
// (/sg/<cell>/check), the watch service (/sg/<cell>/watch) and the
// conditions topic (rt/sg/<cell>/conditions). The I/O loop hands it the
// cycle thread's change records as it folds them; it keeps the graph of the
// newest event and the last events' changes, so a check can be answered at
// any of them.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "cycle_loop.hpp"
#include "sg/conditions/action.hpp"
#include "sg/conditions/evaluate.hpp"
#include "sg/conditions/watch.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/service.hpp"

namespace sg::service {

// A triplet of the graph with its objects' types (what cond::Graph needs).
struct Fact {
  std::string subject;
  TypeId subject_type{};
  RelationId relation{};
  std::string object;
  TypeId object_type{};
};

// The graph as the events leave it, and the changes of the last `depth`
// events: the graph at any event from oldest() to newest() is the newest
// with the newer ones undone. The objects of the graph are those its
// triplets name (with the types the cycle thread gave them). The newest
// graph is one cond::Graph, kept change by change, never rebuilt.
class GraphHistory {
 public:
  GraphHistory(const CellModel& model, std::size_t depth) : model_(&model), depth_(depth), graph_{cond::Graph(model), {}} {}

  // The change stream broke: the graph is cleared, and the whole one comes
  // as additions before the next rebase().
  void reset();
  void add(Fact f);
  void remove(const Fact& f);
  // Closes the changes since the last call as event `number`.
  void end_event(std::uint64_t number, std::int64_t stamp_ns);
  // Closes the whole graph after a reset as standing at `number`: the
  // history starts again there.
  void rebase(std::uint64_t number, std::int64_t stamp_ns);

  [[nodiscard]] std::uint64_t newest() const noexcept { return newest_; }
  [[nodiscard]] std::uint64_t oldest() const noexcept { return oldest_; }
  [[nodiscard]] std::int64_t stamp_ns(std::uint64_t number) const;
  // The graph as the changes so far leave it (at newest(), once closed).
  [[nodiscard]] const cond::Graph& graph() const noexcept { return graph_.graph; }
  // A copy of the graph at event `number` (oldest() to newest()).
  [[nodiscard]] cond::Graph graph_at(std::uint64_t number) const;
  // What the last closed event changed: its relations, and whether the set
  // of objects changed.
  [[nodiscard]] const std::vector<RelationId>& changed_relations() const noexcept { return changed_relations_; }
  [[nodiscard]] bool objects_changed() const noexcept { return objects_changed_; }
  // Its triplets added and removed, numbered as graph()'s objects (what
  // WatchSet's finer update reads); empty when objects_changed(), which
  // tells a watch set to evaluate everything.
  [[nodiscard]] const std::vector<Triplet>& added_triplets() const noexcept { return added_triplets_; }
  [[nodiscard]] const std::vector<Triplet>& removed_triplets() const noexcept { return removed_triplets_; }

 private:
  struct Event {
    std::uint64_t number = 0;
    std::int64_t stamp_ns = 0;
    std::vector<Fact> added, removed;
  };
  // A graph with, per object number, how many of its triplets name the
  // object: an object comes with its first triplet and goes with its last.
  struct Counted {
    cond::Graph graph;
    std::vector<std::uint32_t> uses;
    // True if the triplet is new (or was there, for erase); `objects` is
    // set when an object came or went.
    bool insert(const Fact& f, bool& objects);
    bool erase(const Fact& f, bool& objects);
  };
  const CellModel* model_;
  std::size_t depth_;
  Counted graph_;  // at newest_, with the pending changes
  std::deque<Event> events_;  // oldest_ + 1 ... newest_
  Event pending_;
  std::uint64_t newest_ = 0, oldest_ = 0;
  std::int64_t base_stamp_ns_ = 0;  // the stamp of event oldest_
  std::vector<RelationId> changed_relations_;
  std::vector<Triplet> added_triplets_, removed_triplets_;
  bool objects_changed_ = false, pending_objects_changed_ = false;
};

struct ConditionLimits {
  std::size_t history_events = 1024;  // events a check can go back
  std::size_t watch_capacity = 256;
  std::size_t queue_capacity = 64;    // requests waiting; beyond it refused
  std::size_t per_pass = 16;          // requests answered per pass of the I/O loop
};

struct ConditionEndpoints {
  dds_entity_t check_requests = 0, check_replies = 0, watch_requests = 0, watch_replies = 0, conditions = 0;
};

// Where a failed check's reasons are measured: the cycle thread's rings
// (CycleLoop::measure_requests, measure_replies). Without them, answers
// carry no measures (the tables' refusals still).
struct MeasureChannel {
  rt::SpscRing<MeasureRequest>* requests = nullptr;
  rt::SpscRing<MeasureReply>* replies = nullptr;
  std::chrono::nanoseconds patience{};  // how long a reply waits for its measures
};

class ConditionService {
 public:
  using Clock = std::chrono::steady_clock;
  ConditionService(const CellModel& model, ConditionEndpoints endpoints, std::uint64_t run_id, const ConditionLimits& limits);

  // The cell's actions (for action checks) and watches (never removed by a
  // client), as its actions file has them. Call before serving.
  Expected<Ok> configure(cond::CellConditions conditions);
  // Failed checks at the newest event get their reasons measured through
  // `channel`: the reply waits for them, up to channel.patience.
  void measure_with(MeasureChannel channel) noexcept { measures_ = channel; }

  // The change records, as the I/O loop folds them.
  void reset() { history_.reset(); }
  void take(const ChangeRecord& rec);
  // A cycle's end: its event number, or nullopt for the cycle that rebuilt
  // the graph after a reset (then `standing_at`, the publisher's number).
  void end_cycle(std::optional<std::uint64_t> event, std::uint64_t standing_at, std::int64_t stamp_ns);

  // Takes the requests that came into the queue (replying "busy" to those
  // beyond it) and answers up to ConditionLimits::per_pass of them; and
  // those that waited for their client or their measures.
  void serve();
  // Takes the requests that came into the queue, as serve(), and answers
  // up to `max_answers` of them: the request listener's part.
  void serve_arrived(std::size_t max_answers);
  // Removes the watches of clients that are gone. Now and then.
  void forget_gone_clients();

  [[nodiscard]] std::uint64_t answered() const noexcept { return answered_; }
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_busy_; }
  [[nodiscard]] std::size_t queue_capacity() const noexcept { return limits_.queue_capacity; }
  [[nodiscard]] std::size_t queued() const noexcept { return queue_.size(); }
  [[nodiscard]] const cond::WatchSet& watches() const noexcept { return watches_; }
  [[nodiscard]] const GraphHistory& history() const noexcept { return history_; }

 private:
  struct Request {
    bool watch = false;  // else a check
    dds::RequestHeader header;
    dds_instance_handle_t writer = 0;
    Clock::time_point arrived;
    // check
    std::string condition, action;
    std::vector<std::string> args;
    bool post = false;
    std::uint64_t event_number = 0;
    std::uint32_t max_bindings = 0;
    // watch
    std::uint8_t operation = 0;
    std::string name;
  };
  // A check answered whose reply waits for its reasons' measures.
  struct Checked {
    Request request;
    std::uint64_t at = 0;  // the event answered at
    std::string error;
    std::optional<cond::Answer> answer;
    std::vector<std::uint64_t> tags;  // per reason: the measure asked and not yet in, or 0
    Clock::time_point deadline;
  };
  struct WatchInfo {
    bool from_config = false;
    dds_instance_handle_t owner = 0;  // the request writer of the client that added it
    std::uint64_t since = 0;
  };
  void take_requests();
  void answer_queued(std::size_t max_answers);
  bool ready(const Request& r);  // the client can take the reply
  void answer_check(const Request& r);
  bool ask_measures(Checked& c);  // false: nothing to measure, send it now
  void collect_measures();
  void send_check(const Checked& c);
  void answer_watch(const Request& r);
  void refuse_busy(const Request& r);
  void publish_conditions(const std::vector<std::uint32_t>& flipped, const std::vector<std::string>& added,
                          const std::vector<std::string>& removed);
  Expected<std::uint32_t> add_watch(std::string name, cond::Condition condition, bool from_config,
                                    dds_instance_handle_t owner, std::vector<std::uint32_t>& flipped);

  const CellModel& model_;
  ConditionEndpoints ep_;
  std::uint64_t run_id_;
  ConditionLimits limits_;
  GraphHistory history_;
  cond::CellConditions cell_;  // the cell's actions and configured watches
  cond::WatchSet watches_;
  std::map<std::uint32_t, WatchInfo> watch_info_;
  dds::BoundedQueue<Request> queue_;
  std::vector<Request> waiting_;  // answered, but the client cannot take the reply yet
  MeasureChannel measures_;
  std::vector<Checked> measuring_;  // at most queue_capacity
  std::uint64_t next_tag_ = 1;
  std::set<dds_instance_handle_t> ready_clients_;
  std::uint64_t answered_ = 0, refused_busy_ = 0;
};

}  // namespace sg::service
