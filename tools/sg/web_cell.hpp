// One cell as sg web shows it: a follower of the cell's topics (the graph
// stream, the conditions, the status) on its own thread, the graph drawn by
// Graphviz after every change, the event timeline (bounded), the watches
// with why each one not held does not hold (asked of sgd's check service on
// a second thread), and whether sgd is there. Everything is read under one
// mutex and served as JSON; version() moves on every change, for the page's
// stream.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "sg/io/graph_format.hpp"

namespace sg::tools {

struct WebCellOptions {
  std::string cell;
  std::optional<std::filesystem::path> dds_config;
  std::string stack_relation = "on_top_of";  // objects it joins are drawn as a stack
  std::size_t timeline = 10000;              // events kept for the timeline
};

class WebCell {
 public:
  // Sections of the state, for what changed.
  enum Section : unsigned { kGraph = 1, kEvents = 2, kConditions = 4, kStatus = 8, kConnection = 16 };

  explicit WebCell(WebCellOptions options);
  ~WebCell();
  WebCell(const WebCell&) = delete;
  WebCell& operator=(const WebCell&) = delete;

  // Starts following; false (with the reason) when DDS cannot be set up.
  bool start(std::string& why);
  void stop();

  [[nodiscard]] const std::string& cell() const noexcept { return options_.cell; }

  // The state's version; waits up to `timeout` for it to pass `seen`.
  std::uint64_t wait_for_change(std::uint64_t seen, std::chrono::milliseconds timeout);

  // JSON of each section (docs/VIEW.md "JSON endpoints").
  nlohmann::json graph_json(bool with_svg) const;
  std::string svg() const;
  // Events after `since` (number), at most `limit`, newest last; those
  // that change `object` (subject or object) or `relation`, when given.
  nlohmann::json events_json(std::uint64_t since, std::size_t limit, const std::string& object,
                             const std::string& relation) const;
  nlohmann::json conditions_json() const;
  nlohmann::json status_json() const;
  nlohmann::json connection_json() const;
  // What the page's stream sends: every section that changed since
  // version `since` (all of them for 0), with the events after
  // `events_after`. Returns the version it stands at.
  std::uint64_t update_json(std::uint64_t since, std::uint64_t& events_after, nlohmann::json& out) const;

 private:
  struct Event {
    std::uint64_t seq = 0;  // the timeline's own number, across runs of sgd
    std::uint64_t run_id = 0;
    std::uint64_t number = 0, cycle = 0;
    std::int64_t stamp_ns = 0;
    std::vector<io::NamedTriplet> added, removed;
  };
  struct Watch {
    std::string name, condition, origin;
    bool holds = false;
    std::uint64_t since = 0;
    std::string explanation;  // when not held: why, as sgd answers (empty until asked)
    std::optional<std::uint64_t> asked_since;  // the `since` it was asked at
  };
  struct Dds;
  void follow();
  void explain();
  void changed(unsigned sections);  // under mutex_
  // Draws the graph as it stands (outside mutex_: Graphviz takes a few ms).
  void redraw();

  WebCellOptions options_;
  std::unique_ptr<Dds> dds_;
  std::atomic<bool> stopping_{false};
  std::thread follower_, explainer_;

  mutable std::mutex mutex_;
  std::condition_variable changed_cv_;
  std::uint64_t version_ = 0;
  std::uint64_t section_version_[5] = {0, 0, 0, 0, 0};
  // The graph.
  bool graph_seen_ = false;
  std::uint64_t run_id_ = 0, cycle_ = 0, event_number_ = 0;
  std::int64_t stamp_ns_ = 0;
  std::vector<io::NamedTriplet> graph_;  // in order of first appearance
  std::vector<io::NamedTriplet> last_added_, last_removed_;
  std::string svg_, svg_error_;
  // The timeline.
  std::deque<Event> events_;
  std::uint64_t events_total_ = 0;
  // The watches, and the conditions topic's event.
  std::vector<Watch> watches_;
  std::uint64_t conditions_event_ = 0;
  std::condition_variable explain_cv_;
  // The status, and when it came.
  nlohmann::json status_;
  std::optional<std::chrono::steady_clock::time_point> status_at_;
  bool connected_ = false;
};

}  // namespace sg::tools
