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
#include <variant>
#include <vector>

#include "sg/io/cell_input.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/cycle_input.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/number_text.hpp"
#include "sg/step.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Runs the scene-graph engine over a pose log (JSON Lines, docs/SEMANTICS.md),
offline and deterministic: cycles at t0 + k*P (t0 = the first frame's time),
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
  std::filesystem::path config;
  std::filesystem::path poses;
  std::optional<std::int64_t> period_ns;
  std::vector<std::int64_t> at_ns;  // sorted
  bool has_at = false;
  io::Format format = io::Format::kText;
};

// --period-ms: milliseconds read as the pose log's times are, at least 1 ns.
const CLI::Validator& period_ms() {
  static const CLI::Validator v(
      [](const std::string& text) {
        const std::optional<std::int64_t> ns = cli::parse_time(text, io::kMillisecondsDigits);
        return ns && *ns > 0 ? std::string()
                             : "needs a positive number of milliseconds (at least 1 ns), not '" + text + "'";
      },
      "P");
  return v;
}

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  o.config = cli::default_cell_config();
  std::string at_text;
  cli::CommandLine line("sg eval", kDescription);
  CLI::App& app = line.app();
  app.add_option("--config", o.config,
                 "the cell (types, plugins, thresholds, tables);\n"
                 "default: the thesis cell, config/thesis_cell.toml")
      ->option_text("CELL.toml");
  app.add_option("--poses", o.poses, "the pose log to evaluate")->option_text("LOG.jsonl REQUIRED")->required();
  app.add_option_function<std::string>(
         "--period-ms", [&o](const std::string& v) { o.period_ns = cli::parse_time(v, io::kMillisecondsDigits); },
         "the cycle period in ms, rounded to the nanosecond;\n"
         "default: the cell's [cell].period_ms (rounded the same way)")
      ->check(period_ms())
      ->option_text("P");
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

// t0 + k·period, exactly; INT64_MAX when that lies beyond the times sg keeps
// (only a last cycle after a frame within one period of that limit can).
std::int64_t cycle_time(std::int64_t t0, std::uint64_t k, std::uint64_t period) {
  // As uint64: the room above t0, and the sum, wrap as int64 arithmetic would.
  const std::uint64_t room =
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) - static_cast<std::uint64_t>(t0);
  if (k > room / period) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(t0) + k * period);
}

// The log's frames without what the cell refuses (found here, so that it is
// reported with its line); every issue is reported on stderr, in line order.
// nullopt: the log cannot be read (reported).
std::optional<std::vector<io::LogFrame>> load_frames(const Options& o, const CellModel& model,
                                                     std::size_t& issue_count) {
  std::vector<io::LogIssue> issues;
  Expected<std::vector<io::LogFrame>> frames = io::read_pose_log(o.poses, issues);
  if (!frames) {
    std::cerr << "sg eval: " << frames.error().message << '\n';
    return std::nullopt;
  }
  io::CellInputCheck cell_input(model);
  for (io::LogFrame& f : *frames) {
    for (const std::string& id : f.removed) cell_input.left(id);
    std::erase_if(f.objects, [&](const io::LogObject& obj) {
      const std::string why = cell_input.refusal(obj);
      if (why.empty()) return false;
      issues.push_back({f.line, "object '" + obj.id + "': " + why + "; object skipped"});
      return true;
    });
  }
  std::sort(issues.begin(), issues.end(), [](const auto& a, const auto& b) { return a.line < b.line; });
  for (const io::LogIssue& issue : issues) {
    std::cerr << o.poses.string() << ":" << issue.line << ": " << issue.message << '\n';
  }
  issue_count = issues.size();
  return std::move(*frames);
}

// What the summary says of a run.
struct Totals {
  std::uint64_t changes = 0;
  std::size_t input_issues = 0;
  std::chrono::nanoseconds busy{0}, worst{0};
  StepStats stats;

  void add(const StepResult& r, std::chrono::nanoseconds spent) {
    busy += spent;
    worst = std::max(worst, spent);
    for (std::size_t e = 0; e < stats.rejected.size(); ++e) stats.rejected[e] += r.stats.rejected[e];
    stats.pool_full += r.stats.pool_full;
    stats.plugin_errors += r.stats.plugin_errors;
    if (r.changed) ++changes;
  }
};

// With --at: the whole graph at each requested time, printed once the
// cycles have passed it.
class GraphsAt {
 public:
  GraphsAt(const Options& o, const CellModel& model, const SceneState& state)
      : o_(o), model_(model), state_(state) {}

  // Every requested time before `cycle_ns` sees the graph as it stands now
  // (nullopt: every time left, after the last cycle).
  void print_until(std::optional<std::int64_t> cycle_ns) {
    while (next_ < o_.at_ns.size() && (!cycle_ns || o_.at_ns[next_] < *cycle_ns)) {
      graph_.clear();
      state_.snapshot(graph_);
      io::write_graph(std::cout, o_.format, o_.at_ns[next_], io::named(model_, state_, graph_));
      ++next_;
    }
  }

 private:
  const Options& o_;
  const CellModel& model_;
  const SceneState& state_;
  std::size_t next_ = 0;
  std::vector<Triplet> graph_;
};

// Without --at: the changes of a cycle, each list in the stable order.
void print_changes(const Options& o, const CellModel& model, const SceneState& state, const StepResult& r,
                   std::int64_t t, std::uint64_t k) {
  std::vector<Triplet> added(r.added.begin(), r.added.end());
  std::vector<Triplet> removed(r.removed.begin(), r.removed.end());
  std::sort(added.begin(), added.end(), state.stable_order());
  std::sort(removed.begin(), removed.end(), state.stable_order());
  io::write_changes(std::cout, o.format, t, k, io::named(model, state, added), io::named(model, state, removed));
}

// Merges into `input` the frames due at `t` from `next_frame` on. A removal
// of an id that is neither in the cell nor posed earlier in this cycle is
// the log's mistake (a typo, a second removal): said with its line and
// counted; the engine ignores it.
void take_due(const Options& o, const SceneState& state, const std::vector<io::LogFrame>& frames, std::int64_t t,
              std::size_t& next_frame, io::CycleInput& input, Totals& totals) {
  input.clear();
  for (; next_frame < frames.size() && frames[next_frame].t_ns <= t; ++next_frame) {
    const io::LogFrame& f = frames[next_frame];
    for (const std::string& id : f.removed) {
      const bool in_cell = state.find_object(id).has_value() && !input.removed_now(id);
      if (!in_cell && !input.has_pose(id)) {
        std::cerr << o.poses.string() << ":" << f.line << ": removed '" << id
                  << "' is not in the cell; removal ignored\n";
        ++totals.input_issues;
      }
    }
    input.add(f);
  }
}

// Runs `cycles` cycles from the first frame's time on, printing the changes
// (or, with --at, the graphs at the requested times).
void run_cycles(const Options& o, const Expected<CellModel>& model, SceneState& state,
                const std::vector<io::LogFrame>& frames, std::int64_t period_ns, std::uint64_t cycles,
                Totals& totals) {
  const std::int64_t t0 = frames.front().t_ns;
  const auto period = static_cast<std::uint64_t>(period_ns);
  GraphsAt graphs(o, *model, state);
  io::CycleInput input;  // the frames due in the cycle, merged
  std::size_t next_frame = 0;
  for (std::uint64_t k = 0; k < cycles; ++k) {
    const std::int64_t t = cycle_time(t0, k, period);
    if (o.has_at) graphs.print_until(t);
    take_due(o, state, frames, t, next_frame, input, totals);
    const auto start = std::chrono::steady_clock::now();
    const StepResult r = step(state, input.frame(t));
    totals.add(r, std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start));
    if (r.changed && !o.has_at) print_changes(o, *model, state, r, t, k);
  }
  if (o.has_at) graphs.print_until(std::nullopt);
}

void print_summary(std::uint64_t cycles, std::int64_t period_ns, const Totals& totals) {
  const double mean_us =
      std::chrono::duration<double, std::micro>(totals.busy).count() / static_cast<double>(cycles);
  std::cerr << "sg eval: " << cycles << " cycles of " << number_text(static_cast<double>(period_ns) / 1e6)
            << " ms, " << totals.changes << " with changes, " << totals.input_issues << " input issues; step() mean "
            << number_text(mean_us) << " us, max "
            << number_text(std::chrono::duration<double, std::micro>(totals.worst).count()) << " us\n";
  const StepStats& s = totals.stats;
  if (s.rejected_total() > 0 || s.pool_full > 0 || s.plugin_errors > 0) {
    std::cerr << "sg eval: the engine refused " << s.rejected_total() << " samples; " << s.pool_full
              << " triplets did not fit capacity.triplets; " << s.plugin_errors << " plugin errors\n";
  }
}

// Loads the cell and the log, evaluates the log, and says what it took.
int run(const Options& o) {
  Expected<CellModel> model = load_cell_model(o.config);
  if (!model) {
    std::cerr << "sg eval: " << model.error().message << '\n';
    return cli::kExitBadInput;
  }
  for (const std::string& w : model->warnings()) std::cerr << "sg eval: warning: " << w << '\n';
  Totals totals;
  const std::optional<std::vector<io::LogFrame>> frames = load_frames(o, *model, totals.input_issues);
  if (!frames) return cli::kExitBadInput;
  if (frames->empty()) {
    std::cerr << "sg eval: " << o.poses.string() << ": no valid frame\n";
    return cli::kExitOk;
  }
  SceneState state(*model);
  const std::int64_t period_ns = o.period_ns ? *o.period_ns : io::round_to_ns(model->config().period_s);
  state.set_period_ns(period_ns);  // dwells count cycles of the period evaluated at
  // Cycle k runs at t0 + k·P, in integers: no rounding, so a frame is due
  // exactly when t <= that time. The last cycle is the first at or after
  // the last frame, so that it is consumed even off the grid. The log is in
  // time order (read_pose_log skips a frame going back), so the span is
  // >= 0; as uint64 it holds any two int64 times.
  const std::uint64_t span =
      static_cast<std::uint64_t>(frames->back().t_ns) - static_cast<std::uint64_t>(frames->front().t_ns);
  const auto period = static_cast<std::uint64_t>(period_ns);
  const std::uint64_t cycles = span / period + (span % period != 0 ? 1 : 0) + 1;
  run_cycles(o, model, state, *frames, period_ns, cycles, totals);
  print_summary(cycles, period_ns, totals);
  return cli::kExitOk;
}

}  // namespace

int eval_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
