// sg::client: what a cobot program needs of a live cell (docs/CLIENT.md).
// It asks sgd's check service (/sg/<cell>/check), registers watches with its
// watch service (/sg/<cell>/watch) and follows the cell's conditions topic
// (rt/sg/<cell>/conditions) — docs/DDS.md "Conditions and watches". The
// condition language is docs/CONDITIONS.md.
//
// This header names no DDS type: a program needs find_package(sg) and
// target_link_libraries(... sg::client) only.
//
// Thread safety: every member function may be called from any thread; calls
// to the services are serialized. on_change's callbacks run in the thread
// that calls poll(), never while the client holds a lock (a callback may
// call the client).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sg {

// No DDS participant could be made, no reply came within 5 s, or sgd refused
// a watch. bad_config(): the DDS config file was at fault (missing, refused).
class ClientError : public std::runtime_error {
 public:
  explicit ClientError(const std::string& what, bool bad_config = false)
      : std::runtime_error(what), bad_config_(bad_config) {}
  [[nodiscard]] bool bad_config() const noexcept { return bad_config_; }

 private:
  bool bad_config_;
};

// One literal of the condition under the nearest binding, and its truth.
struct Literal {
  std::string text;
  bool holds = false;
};

// Why an atom of a failed check is as it is, in the numbers of the plugin
// that decides it ("gap 12.4 mm > 5 mm (create); overlap 64 % ≥ 20 %
// (create)"), or why it cannot be (the cell's tables do not admit it).
struct Reason {
  std::string atom;  // one of Answer::missing (must_hold) or Answer::present
  bool must_hold = true;
  std::string why;
};

// sgd's answer to a check (idl/sg_msgs/srv/Check.srv), copied out.
struct Answer {
  // false: sgd did not understand the request (error: a parse error with its
  // column and a caret under the fault, an unknown action, an event sgd no
  // longer keeps) or was too busy ("sgd is busy ...").
  bool understood = false;
  std::string error;
  bool holds = false;
  // The graph event it was answered at; the oldest and newest sgd keeps.
  std::uint64_t event_number = 0, oldest_event_number = 0, newest_event_number = 0;
  // The free variables and the first bindings that satisfy it (one value per
  // variable); binding_count counts them all.
  std::vector<std::string> variables;
  std::vector<std::vector<std::string>> bindings;
  std::uint64_t binding_count = 0;
  // When it does not hold: the nearest binding, its literals with their
  // truth, the atoms missing and those present that must not be.
  std::vector<std::string> nearest;
  std::vector<Literal> literals;
  std::vector<std::string> missing, present;
  // Ids the condition names that the graph does not hold.
  std::vector<std::string> warnings;
  // For its ground missing and present atoms (at most 16), when answered at
  // the newest event: measured in the cycle after it.
  std::vector<Reason> reasons;
  // The answer in words, as sg check and sg watch print it.
  std::string explanation;
};

class Client {
 public:
  // Called with the watch's new truth and the event it took it at.
  using Callback = std::function<void(bool holds, std::uint64_t event_number)>;
  // Returns false to stop a wait early (e.g. on Ctrl-C).
  using KeepWaiting = std::function<bool()>;
  static constexpr std::chrono::milliseconds kForever = std::chrono::milliseconds::max();

  // A client of cell `cell` (sgd's --cell). `dds_config`: a Cyclone XML file
  // (sgd's --dds-config); nullopt: CYCLONEDDS_URI or Cyclone's defaults.
  // Throws ClientError. It does not wait for sgd: see wait_for_service().
  explicit Client(const std::string& cell, const std::optional<std::filesystem::path>& dds_config = std::nullopt);
  ~Client();  // removes this client's watches (sgd also does when it is gone)
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  [[nodiscard]] const std::string& cell() const noexcept;

  // Whether sgd serves the cell's check and watch services, waiting up to
  // `timeout` for them to be discovered.
  bool wait_for_service(std::chrono::milliseconds timeout);

  // The condition's answer at graph event `event` (0: the newest).
  Answer check(const std::string& condition, std::uint64_t event = 0);
  // Action `action`'s pre (post = false) or post condition with `args` bound
  // to its parameters in order; parameters left out stay free variables.
  Answer check_action(const std::string& action, const std::vector<std::string>& args, bool post,
                      std::uint64_t event = 0);

  // Waits until the condition holds, up to `timeout`: by a check, then a
  // watch of sgd's and its flips on the conditions topic. The answer at the
  // event it came to hold (holds = true), or at the timeout the newest
  // answer, which says why not (holds = false); understood = false at once
  // for a condition sgd cannot parse. Throws ClientError when sgd does not
  // answer or refuses the watch.
  Answer wait_for(const std::string& condition, std::chrono::milliseconds timeout,
                  const KeepWaiting& keep_waiting = {});
  // The same for an action's pre or post condition. Watches take no actions,
  // so this checks each graph event in turn, from event `from_event`
  // (nullopt: the newest now) on, as long as sgd keeps it: it misses no
  // event at which the condition held, however briefly (a cobot program
  // passes the event its last wait ended at).
  Answer wait_for_action(const std::string& action, const std::vector<std::string>& args, bool post,
                         std::chrono::milliseconds timeout, std::optional<std::uint64_t> from_event = std::nullopt);

  // Registers watch `name` (unique in the cell) of `condition` with sgd and
  // returns its truth now; from then on poll() calls `callback` each time it
  // flips. Throws ClientError when sgd refuses it (a parse error, a name
  // taken, the watch set full).
  bool on_change(const std::string& name, const std::string& condition, Callback callback);
  // Removes watch `name` of this client's; false when it had none.
  bool remove_watch(const std::string& name);
  // Waits up to `timeout` for the conditions topic and calls the callbacks
  // of the watches that flipped, in order; how many it called. A callback's
  // exception leaves poll(); the flips not yet called back are kept for the
  // next poll(), in order.
  std::size_t poll(std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg
