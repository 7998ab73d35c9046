// sgd's I/O thread: it owns every DDS call. It takes the cell's pose samples
// (pose_intake.hpp) into the mailbox, folds the cycle thread's change queue
// into its copy of the graph and publishes it by the graph-stream protocol
// (sg/dds/graph_stream.hpp), and publishes the status and the diagnostics.
// It also watches the status topic for another sgd of the same cell.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "condition_service.hpp"
#include "cycle_loop.hpp"
#include "pose_intake.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/graph_stream.hpp"

namespace sg::service {

using Clock = std::chrono::steady_clock;

// Who this sgd is, as its status says it: another sgd of the cell, or a
// subscriber, tells runs apart by it.
struct Identity {
  std::uint64_t run_id = 0;  // never 0
  std::string host;
  std::int32_t pid = 0;
  std::int64_t started_wall_ns = 0;  // the system clock at start
};

// This run's identity: a new run id (random, never 0), the host name, the pid.
Identity new_identity();

// sgd's readers and writers.
struct Endpoints {
  dds_entity_t poses = 0, graph = 0, events = 0, status = 0, diagnostics = 0;
  dds_entity_t status_reader = 0;  // other sgd of the cell
  ConditionEndpoints conditions;   // the check and watch services, the conditions topic
};

// Another sgd of the cell, as its status says it; nullopt if none spoke
// within the wait. At start-up: a transient-local status that comes is
// checked to be live (a second one must follow within two status periods),
// so that an sgd that was killed a moment ago does not stop its successor.
struct OtherSgd {
  std::uint64_t run_id = 0;
  std::string host;
  std::int32_t pid = 0;
  double uptime_s = 0;
};
std::optional<OtherSgd> find_other_sgd(dds_entity_t status_reader, std::uint64_t own_run_id,
                                       std::chrono::milliseconds discovery);
// "sgd pid 1234 on host 'cell-pc', running for 12.5 s (run 0x...)".
std::string describe(const OtherSgd& other);

struct Service {
  std::string cell;
  const CellModel& model;
  CycleLoop& loop;
  const dds::Participant& participant;
  Endpoints endpoints;
  std::string realtime;  // what the real-time set-up obtained, as Status_ says it
  Clock::time_point started;
  Identity identity;
  ConditionLimits condition_limits;
  // The cell's actions and watches (its actions file's), for the condition service.
  cond::CellConditions conditions;
};

class IoLoop {
 public:
  explicit IoLoop(const Service& s);
  ~IoLoop();  // the request listener is gone before the service it calls
  IoLoop(const IoLoop&) = delete;
  IoLoop& operator=(const IoLoop&) = delete;
  // Registers the service's actions and watches: an error when a watch
  // does not fit.
  Expected<Ok> configure();

  // Until SIGINT or SIGTERM (0), or until an older sgd of the same cell is
  // found (1, said on stderr).
  int run();
  // After the cycle thread stopped: the run in one line.
  void report_stop() const;

 private:
  // A triplet's place in the stable order of sg eval (docs/SEMANTICS.md
  // "Commands"): its subject's appearance, attributes first, the relation's
  // place in the config, its object's appearance. It also identifies the
  // triplet: appearances are never reused.
  using Key = std::tuple<std::uint64_t, bool, std::uint32_t, std::uint64_t>;
  using Change = std::pair<Key, io::NamedTriplet>;

  // Cyclone's data-available listener of the check and watch requests:
  // answers them on the receive thread that took them (docs/DDS.md
  // "Answered where they arrive").
  static void on_request(dds_entity_t reader, void* arg);
  void stop_listening();
  // `f` with the condition service locked: one short step at a time, never
  // around this thread's graph and event writes (a writer that must wait
  // for acknowledgements waits for the receive thread, which may be waiting
  // for this lock in the listener). The service's own writes — replies,
  // the conditions topic — keep the last few samples, far below the
  // unacknowledged bytes at which Cyclone makes a writer wait.
  template <typename F>
  void with_conditions(F&& f) {
    const std::lock_guard<std::mutex> lock(conditions_mutex_);
    f();
  }
  void take_poses();
  void drain_changes();
  void publish_snapshot();
  void publish_status();
  bool older_sgd_found();
  void watch_qos();
  // Endpoints of the cell's topics that can never match sgd's, which
  // Cyclone matches silently not at all: keyed ones (an sg client from
  // before the topics were keyless) and ones of another type name.
  void watch_foreign_endpoints();
  Change change_of(const ChangeRecord& rec) const;

  const Service& s_;
  const dds::Waiter waiter_;
  std::uint64_t log_lines_ = 0;
  PoseIntake intake_;
  dds::GraphPublisher publisher_;
  // Served from two threads: this loop (changes, the waiting requests,
  // status) and the request listener (Cyclone's receive thread).
  std::mutex conditions_mutex_;
  ConditionService conditions_;
  dds_listener_t* listener_ = nullptr;
  // How much of the receive thread the listener may take answering: it runs
  // up a debt of the time it spends, paid back at half the time that
  // passes, and answers while the debt is under 2 ms; else it only queues
  // (refusing beyond the queue) and wakes this loop. So a flood of requests,
  // or a costly one, takes at most half of that thread (which also brings
  // the poses) beyond a 2 ms burst; one client calling back to back, a
  // third of it, is answered there throughout.
  struct ListenerBudget {
    Clock::time_point last{};
    std::int64_t debt_ns = 0;
    bool may_answer(Clock::time_point now) noexcept;
    void spent(Clock::duration d) noexcept { debt_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(d).count(); }
  };
  ListenerBudget budget_;  // under conditions_mutex_
  std::map<Key, io::NamedTriplet> graph_;  // the graph, as folded from the change queue
  std::vector<Change> added_, removed_;
  dds::SceneGraphMessage graph_message_;
  dds::SceneGraphEventMessage event_message_;
  Clock::time_point next_status_, next_retire_;
  std::uint64_t incompatible_qos_ = 0;
  dds_entity_t publications_ = 0, subscriptions_ = 0;  // DDS's built-in discovery topics
  std::uint64_t cyclone_lost_ = 0, cyclone_rejected_ = 0;
  // The status values at the last diagnostics, to tell what grew since.
  std::uint64_t last_overruns_ = 0, last_input_errors_ = 0, last_pool_full_ = 0, last_changes_dropped_ = 0;
  std::uint64_t last_plugin_errors_ = 0;
  std::string first_plugin_error_;  // in words, once the cycle thread has told it
};

}  // namespace sg::service
