// sg eval: runs the engine over a pose log, offline and deterministic
// (docs/SEMANTICS.md "Pose log", "Time"). Cycles at t0 + k·P; each consumes the newest pose of every
// object among the frames with t <= its time. Times are integer
// nanoseconds throughout, so that a log stamped with Unix epoch times is
// evaluated exactly as the same log starting at 0.

#include <algorithm>
#include <chrono>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sg/io/cell_input.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/cycle_input.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"
#include "sg/suggest.hpp"

namespace sg::tools {
namespace {

constexpr const char* kUsage = R"(usage: sg eval [--config CELL.toml] --poses LOG.jsonl [--period-ms P]
               [--at T1,T2,...] [--format text|json]

Runs the scene-graph engine over a pose log (JSON Lines, docs/SEMANTICS.md),
offline and deterministic: cycles at t0 + k*P (t0 = the first frame's time),
each taking the newest pose of every object with t <= the cycle's time, and
the removals ("removed": [ids]) among those frames; the last cycle is the
first at or after the last frame, so every frame is taken. Times are kept
as integer nanoseconds from their text, exactly, from any origin: a log of
Unix epoch times (t ~ 1.7e9) gives the same changes at the same cycles as the
same log starting at 0 (more than 9 decimals are rounded to the nanosecond).

  --config CELL.toml  the cell (types, plugins, thresholds, tables);
                      default: the thesis cell, config/thesis_cell.toml
  --poses LOG.jsonl   the pose log to evaluate
  --period-ms P       the cycle period in ms, rounded to the nanosecond;
                      default: the cell's [cell].period_ms (rounded the same way)
  --at T1,T2,...      print the whole graph as it stood after the last cycle
                      at or before each time (seconds, exactly: a time equal
                      to a frame's shows the graph after that frame's cycle),
                      instead of the changes
  --format text|json  text (default): 't=1.010 + (a, rel, b)' lines (times to
                      the millisecond), or with --at a 't=1.000' line and one
                      '(a, rel, b)' line per triplet; json: one JSON object
                      per line, times exact ("t": 1700000000.123456789)

Bad frames and objects in the log are reported on stderr with their line and
skipped. Exit 0 on success, 2 on bad arguments, a bad config or an unreadable
file.
)";

struct Options {
  std::filesystem::path config;
  std::filesystem::path poses;
  std::optional<std::int64_t> period_ns;
  std::vector<std::int64_t> at_ns;
  bool has_at = false;
  io::Format format = io::Format::kText;
};

int usage_error(const std::string& message) {
  std::cerr << "sg eval: " << message << "\n(run 'sg eval --help' for the options)\n";
  return cli::kExitBadInput;
}

// t0 + k·period, exactly; INT64_MAX when that lies beyond the times sg keeps
// (only a last cycle after a frame within one period of that limit can).
std::int64_t cycle_time(std::int64_t t0, std::uint64_t k, std::uint64_t period) {
  // As uint64: the room above t0, and the sum, wrap as int64 arithmetic would.
  const std::uint64_t room =
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) - static_cast<std::uint64_t>(t0);
  if (k > room / period) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(t0) + k * period);
}

}  // namespace

int eval_main(int argc, char** argv) {
  Options opt;
  opt.config = cli::default_cell_config();
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&]() -> std::optional<std::string_view> {
      if (i + 1 >= argc) return std::nullopt;
      return std::string_view(argv[++i]);
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return cli::kExitOk;
    }
    const auto v = value();
    if (!v) return usage_error(std::string(a) + " needs a value");
    if (a == "--config") {
      opt.config = std::string(*v);
    } else if (a == "--poses") {
      opt.poses = std::string(*v);
    } else if (a == "--period-ms") {
      opt.period_ns = cli::parse_time(*v, io::kMillisecondsDigits);
      if (!opt.period_ns || *opt.period_ns <= 0) {
        return usage_error("--period-ms needs a positive number of milliseconds (at least 1 ns), not '" +
                           std::string(*v) + "'");
      }
    } else if (a == "--at") {
      const auto list = cli::parse_time_list(*v);
      if (!list) return usage_error("--at needs comma-separated times in seconds, e.g. --at 1,11.5");
      opt.at_ns = *list;
      opt.has_at = true;
    } else if (a == "--format") {
      if (*v == "text") {
        opt.format = io::Format::kText;
      } else if (*v == "json") {
        opt.format = io::Format::kJson;
      } else {
        return usage_error("--format is text or json, not '" + std::string(*v) + "'");
      }
    } else {
      --i;
      return usage_error("unknown option '" + std::string(a) + "'" +
                         did_you_mean(a, {"--config", "--poses", "--period-ms", "--at", "--format", "--help"}));
    }
  }
  if (opt.poses.empty()) return usage_error("--poses LOG.jsonl is required");

  Expected<CellModel> model = load_cell_model(opt.config);
  if (!model) {
    std::cerr << "sg eval: " << model.error().message << '\n';
    return cli::kExitBadInput;
  }
  for (const std::string& w : model->warnings()) std::cerr << "sg eval: warning: " << w << '\n';
  std::vector<io::LogIssue> issues;
  Expected<std::vector<io::LogFrame>> frames = io::read_pose_log(opt.poses, issues);
  if (!frames) {
    std::cerr << "sg eval: " << frames.error().message << '\n';
    return cli::kExitBadInput;
  }

  // What the cell refuses, found here so that it is reported with its line.
  io::CellInputCheck cell_input(*model);
  for (io::LogFrame& f : *frames) {
    for (const std::string& id : f.removed) cell_input.left(id);
    std::erase_if(f.objects, [&](const io::LogObject& o) {
      const std::string why = cell_input.refusal(o);
      if (why.empty()) return false;
      issues.push_back({f.line, "object '" + o.id + "': " + why + "; object skipped"});
      return true;
    });
  }
  std::sort(issues.begin(), issues.end(), [](const auto& a, const auto& b) { return a.line < b.line; });
  for (const io::LogIssue& issue : issues) {
    std::cerr << opt.poses.string() << ":" << issue.line << ": " << issue.message << '\n';
  }
  if (frames->empty()) {
    std::cerr << "sg eval: " << opt.poses.string() << ": no valid frame\n";
    return cli::kExitOk;
  }

  SceneState state(*model);
  const std::int64_t period_ns = opt.period_ns ? *opt.period_ns : io::round_to_ns(model->config().period_s);
  state.set_period_ns(period_ns);  // dwells count cycles of the period evaluated at
  const std::int64_t t0 = frames->front().t_ns;
  // Cycle k runs at t0 + k·P, in integers: no rounding, so a frame is due
  // exactly when t <= that time. The last cycle is the first at or after
  // the last frame, so that it is consumed even off the grid. The log is in
  // time order (read_pose_log skips a frame going back), so the span is
  // >= 0; as uint64 it holds any two int64 times.
  const std::uint64_t span = static_cast<std::uint64_t>(frames->back().t_ns) - static_cast<std::uint64_t>(t0);
  const auto period = static_cast<std::uint64_t>(period_ns);
  const std::uint64_t cycles = span / period + (span % period != 0 ? 1 : 0) + 1;

  std::vector<std::int64_t> at = opt.at_ns;
  std::sort(at.begin(), at.end());
  std::size_t next_at = 0;
  std::vector<Triplet> graph;
  // Every requested time before `cycle_ns` sees the graph as it stands now
  // (all: the graph after the last cycle).
  auto print_graph_until = [&](std::optional<std::int64_t> cycle_ns) {
    while (next_at < at.size() && (!cycle_ns || at[next_at] < *cycle_ns)) {
      graph.clear();
      state.snapshot(graph);
      io::write_graph(std::cout, opt.format, at[next_at], io::named(*model, state, graph));
      ++next_at;
    }
  };

  io::CycleInput input;  // the frames due in the cycle, merged
  std::vector<Triplet> added, removed;
  std::size_t next_frame = 0;
  std::chrono::nanoseconds busy{0}, worst{0};
  std::uint64_t changes = 0;
  std::size_t input_issues = issues.size();
  StepStats totals;
  for (std::uint64_t k = 0; k < cycles; ++k) {
    const std::int64_t t = cycle_time(t0, k, period);
    if (opt.has_at) print_graph_until(t);
    input.clear();
    for (; next_frame < frames->size() && (*frames)[next_frame].t_ns <= t; ++next_frame) {
      const io::LogFrame& f = (*frames)[next_frame];
      // A removal of an id that is neither in the cell nor posed earlier in
      // this cycle is the log's mistake (a typo, a second removal): said
      // with its line; the engine ignores it.
      for (const std::string& id : f.removed) {
        const bool in_cell = state.find_object(id).has_value() && !input.removed_now(id);
        if (!in_cell && !input.has_pose(id)) {
          std::cerr << opt.poses.string() << ":" << f.line << ": removed '" << id
                    << "' is not in the cell; removal ignored\n";
          ++input_issues;
        }
      }
      input.add(f);
    }
    const auto start = std::chrono::steady_clock::now();
    const StepResult r = step(state, input.frame(t));
    const auto spent = std::chrono::steady_clock::now() - start;
    busy += spent;
    worst = std::max(worst, std::chrono::duration_cast<std::chrono::nanoseconds>(spent));
    for (std::size_t e = 0; e < totals.rejected.size(); ++e) totals.rejected[e] += r.stats.rejected[e];
    totals.pool_full += r.stats.pool_full;
    totals.plugin_errors += r.stats.plugin_errors;
    if (r.changed) {
      ++changes;
      if (!opt.has_at) {
        added.assign(r.added.begin(), r.added.end());
        removed.assign(r.removed.begin(), r.removed.end());
        std::sort(added.begin(), added.end(), state.stable_order());
        std::sort(removed.begin(), removed.end(), state.stable_order());
        io::write_changes(std::cout, opt.format, t, k, io::named(*model, state, added), io::named(*model, state, removed));
      }
    }
  }
  if (opt.has_at) print_graph_until(std::nullopt);

  const double mean_us = std::chrono::duration<double, std::micro>(busy).count() / static_cast<double>(cycles);
  std::cerr << "sg eval: " << cycles << " cycles of " << static_cast<double>(period_ns) / 1e6 << " ms, " << changes
            << " with changes, "
            << input_issues << " input issues; step() mean " << mean_us << " us, max "
            << std::chrono::duration<double, std::micro>(worst).count() << " us\n";
  if (totals.rejected_total() > 0 || totals.pool_full > 0 || totals.plugin_errors > 0) {
    std::cerr << "sg eval: the engine refused " << totals.rejected_total() << " samples; " << totals.pool_full
              << " triplets did not fit capacity.triplets; " << totals.plugin_errors << " plugin errors\n";
  }
  return cli::kExitOk;
}

}  // namespace sg::tools
