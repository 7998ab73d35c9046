// sg eval: runs the engine over a pose log, offline and deterministic
// (docs/SEMANTICS.md "Pose log", "Time"; the run itself is log_run.hpp's),
// printing each cycle's changes or the whole graph at requested times.

#include <algorithm>
#include <chrono>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "log_run.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/number_text.hpp"
#include "sg/step.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Runs the scene-graph engine over a pose log (JSON Lines, docs/SEMANTICS.md;
or the poses of an MCAP recording, docs/MCAP.md), offline and deterministic: cycles at t0 + k*P (t0 = the first frame's time),
each taking the newest pose of every object with t <= the cycle's time, and
the removals ("removed": [ids]) among those frames; the last cycle is the
first at or after the last frame, so every frame is taken. Times are kept
as integer nanoseconds from their text, exactly, from any origin: a log of
Unix epoch times (t ~ 1.7e9) gives the same changes at the same cycles as the
same log starting at 0 (more than 9 decimals are rounded to the nanosecond).
Output, text (default): 't=1.010 + (a, rel, b)' lines (times to the
millisecond), or with --at a 't=1.000' line and one '(a, rel, b)' line per
triplet; json: one JSON object per line, times exact
("t": 1700000000.123456789).
Bad frames and objects in the log are reported on stderr with their line and
skipped. Exit 0 on success, 2 on bad arguments, a bad config or an unreadable
file.)";

struct Options {
  LogOptions log;
  std::vector<std::int64_t> at_ns;  // sorted
  bool has_at = false;
  io::Format format = io::Format::kText;
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  std::string at_text;
  cli::CommandLine line("sg eval", kDescription);
  CLI::App& app = line.app();
  add_log_options(app, o.log, "the pose log to evaluate");
  const CLI::Option* at = cli::add_time_list_option(
      app, "--at", at_text,
      "print the whole graph as it stood after the last cycle\n"
      "at or before each time (seconds, exactly: a time equal\n"
      "to a frame's shows the graph after that frame's cycle),\n"
      "instead of the changes");
  cli::add_format_option(app, o.format);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (at->count() > 0) {
    o.at_ns = cli::parse_time_list(at_text).value();  // time_list() checked it
    std::sort(o.at_ns.begin(), o.at_ns.end());
    o.has_at = true;
  }
  return o;
}

// Without --at: the changes of a cycle, each list in the stable order.
void print_changes(const Options& o, const CellModel& model, const SceneState& state, const StepResult& r,
                   std::int64_t t, std::uint64_t k) {
  std::vector<Triplet> added(r.added.begin(), r.added.end());
  std::vector<Triplet> removed(r.removed.begin(), r.removed.end());
  std::sort(added.begin(), added.end(), state.stable_order());
  std::sort(removed.begin(), removed.end(), state.stable_order());
  io::write_changes(std::cout, o.format, t, k, io::named(model, state, added), io::named(model, state, removed));
}

// Loads the cell and the log, evaluates the log, and says what it took.
int run(const Options& o) {
  std::optional<CellModel> model = o.log.load_cell("sg eval");
  if (!model) return cli::kExitBadInput;
  const std::int64_t period_ns = o.log.period_for(*model);
  std::optional<LogRun> log = LogRun::load("sg eval", o.log.poses, *model, period_ns);
  if (!log) return cli::kExitBadInput;
  if (log->empty()) {
    std::cerr << "sg eval: " << o.log.poses.string() << ": no valid frame\n";
    return cli::kExitOk;
  }
  SceneState state(*model);
  state.set_period_ns(period_ns);  // dwells count cycles of the period evaluated at
  std::vector<Triplet> graph;
  // With --at: the whole graph at each requested time, once the cycles
  // have passed it.
  AtTimes at(o.at_ns, [&](std::int64_t t) {
    graph.clear();
    state.snapshot(graph);
    io::write_graph(std::cout, o.format, t, io::named(*model, state, graph));
  });
  log->run(
      state, [&](std::int64_t t) { if (o.has_at) at.until(t); },
      [&](std::int64_t t, std::uint64_t k, const StepResult& r) {
        if (r.changed && !o.has_at) print_changes(o, *model, state, r, t, k);
      });
  if (o.has_at) at.until(std::nullopt);
  log->print_summary();
  return cli::kExitOk;
}

}  // namespace

int eval_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
