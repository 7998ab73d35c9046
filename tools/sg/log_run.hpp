// The engine's way through a pose log, offline and deterministic
// (docs/SEMANTICS.md "Pose log", "Time"), shared by sg eval and sg check:
// cycles at t0 + k·P, each consuming the newest pose of every object among
// the frames with t <= its time (and the removals among them). Times are
// integer nanoseconds throughout, so that a log stamped with Unix epoch
// times is evaluated exactly as the same log starting at 0.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sg/cell_model.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace CLI {
class App;
}

namespace sg::tools {

// What every tool that runs a pose log is told: the cell, the log, and the
// cycle period.
struct LogOptions {
  std::filesystem::path config = cli::default_cell_config();
  std::filesystem::path poses;
  std::optional<std::int64_t> period_ns;  // nullopt: the cell's [cell].period_ms

  // The period to run at: --period-ms, or the cell's, rounded to the ns.
  [[nodiscard]] std::int64_t period_for(const CellModel& model) const;
  // The cell of --config, its warnings said on stderr after `tool` ("sg
  // eval: warning: ..."); nullopt when it cannot be loaded (said).
  [[nodiscard]] std::optional<CellModel> load_cell(const std::string& tool) const;
};

// --config, --poses (required unless `poses_required` is false;
// `poses_help` says what it is for) and --period-ms (a positive number of
// milliseconds, read exactly, at least 1 ns), the same in every such tool.
// Returns the --poses option.
CLI::Option* add_log_options(CLI::App& app, LogOptions& options, const std::string& poses_help,
                             bool poses_required = true);

// What a run's summary says.
struct LogRunTotals {
  std::uint64_t changes = 0;
  std::size_t input_issues = 0;
  std::chrono::nanoseconds busy{0}, worst{0};
  StepStats stats;
  // The run's first plugin error, in words, with its cycle's time ("" none).
  std::string first_plugin_error;
  std::int64_t first_plugin_error_t_ns = 0;

  void add(const StepResult& r, std::chrono::nanoseconds spent);
};

class LogRun {
 public:
  // The log's frames without what the cell refuses; every issue is said on
  // stderr with the log's path and line, in line order. nullopt: the log
  // cannot be read (said, after `tool`: "sg eval: ..."). `period_ns` > 0.
  static std::optional<LogRun> load(std::string tool, const std::filesystem::path& poses, const CellModel& model,
                                    std::int64_t period_ns);

  [[nodiscard]] bool empty() const noexcept { return frames_.empty(); }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  // The cycles it takes: the last is the first at or after the last frame,
  // so that every frame is taken, even off the grid.
  [[nodiscard]] std::uint64_t cycles() const noexcept;
  [[nodiscard]] std::int64_t first_time() const noexcept { return frames_.front().t_ns; }
  [[nodiscard]] std::int64_t last_time() const noexcept { return frames_.back().t_ns; }

  // Steps `state` through every cycle: `before(t)` with each cycle's time
  // before its step, `after(t, k, result)` after it.
  using Before = std::function<void(std::int64_t t)>;
  using After = std::function<void(std::int64_t t, std::uint64_t k, const StepResult& result)>;
  void run(SceneState& state, const Before& before, const After& after);

  [[nodiscard]] const LogRunTotals& totals() const noexcept { return totals_; }
  // "sg eval: 301 cycles of 10 ms, 12 with changes, 0 input issues; step() ..."
  void print_summary() const;

 private:
  LogRun(std::string tool, std::filesystem::path poses, std::vector<io::LogFrame> frames, std::int64_t period_ns,
         std::size_t issues);
  std::string tool_;
  std::filesystem::path poses_;
  std::vector<io::LogFrame> frames_;
  std::int64_t period_ns_;
  LogRunTotals totals_;
};

// Requested times (sorted), each shown once the cycles have passed it: the
// graph at T is the one after the last cycle at or before T.
class AtTimes {
 public:
  AtTimes(std::span<const std::int64_t> times, std::function<void(std::int64_t t)> show)
      : times_(times), show_(std::move(show)) {}
  // Before a cycle at `cycle_ns` (nullopt: after the last cycle), shows
  // every time before it not yet shown.
  void until(std::optional<std::int64_t> cycle_ns);

 private:
  std::span<const std::int64_t> times_;
  std::function<void(std::int64_t)> show_;
  std::size_t next_ = 0;
};

}  // namespace sg::tools
