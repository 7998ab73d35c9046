#include "log_run.hpp"

#include <algorithm>
#include <iostream>
#include <limits>

#include "sg/dds/recording.hpp"
#include "sg/io/cell_input.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/cycle_input.hpp"
#include "sg/io/time_text.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {
namespace {

// t0 + k·period, exactly; INT64_MAX when that lies beyond the times sg keeps
// (only a last cycle after a frame within one period of that limit can).
std::int64_t cycle_time(std::int64_t t0, std::uint64_t k, std::uint64_t period) {
  // As uint64: the room above t0, and the sum, wrap as int64 arithmetic would.
  const std::uint64_t room =
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) - static_cast<std::uint64_t>(t0);
  if (k > room / period) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(t0) + k * period);
}

// Merges into `input` the frames due at `t` from `next_frame` on. A removal
// of an id that is neither in the cell nor posed earlier in this cycle is
// the log's mistake (a typo, a second removal): said with its line and
// counted; the engine ignores it.
void take_due(const std::filesystem::path& poses, const SceneState& state, const std::vector<io::LogFrame>& frames,
              std::int64_t t, std::size_t& next_frame, io::CycleInput& input, LogRunTotals& totals) {
  input.clear();
  for (; next_frame < frames.size() && frames[next_frame].t_ns <= t; ++next_frame) {
    const io::LogFrame& f = frames[next_frame];
    for (const std::string& id : f.removed) {
      const bool in_cell = state.find_object(id).has_value() && !input.removed_now(id);
      if (!in_cell && !input.has_pose(id)) {
        std::cerr << poses.string() << ":" << f.line << ": removed '" << id
                  << "' is not in the cell; removal ignored\n";
        ++totals.input_issues;
      }
    }
    input.add(f);
  }
}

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

}  // namespace

std::optional<CellModel> LogOptions::load_cell(const std::string& tool) const {
  Expected<CellModel> model = load_cell_model(config);
  if (!model) {
    std::cerr << tool << ": " << model.error().message << '\n';
    return std::nullopt;
  }
  for (const std::string& w : model->warnings()) std::cerr << tool << ": warning: " << w << '\n';
  return std::move(*model);
}

std::int64_t LogOptions::period_for(const CellModel& model) const {
  return period_ns ? *period_ns : io::round_to_ns(model.config().period_s);
}

CLI::Option* add_log_options(CLI::App& app, LogOptions& o, const std::string& poses_help, bool poses_required) {
  app.add_option("--config", o.config,
                 "the cell (types, plugins, thresholds, tables);\n"
                 "default: the thesis cell, config/thesis_cell.toml")
      ->option_text("CELL.toml");
  CLI::Option* poses = app.add_option("--poses", o.poses,
                                      poses_help + ":\na pose log (JSON Lines) or an MCAP recording of\n"
                                                   "'sg record --format mcap' (its poses; docs/MCAP.md)")
                           ->option_text(poses_required ? "LOG.jsonl|REC.mcap REQUIRED" : "LOG.jsonl|REC.mcap")
                           ->required(poses_required);
  app.add_option_function<std::string>(
         "--period-ms", [&o](const std::string& v) { o.period_ns = cli::parse_time(v, io::kMillisecondsDigits); },
         "the cycle period in ms, rounded to the nanosecond;\n"
         "default: the cell's [cell].period_ms (rounded the same way)")
      ->check(period_ms())
      ->option_text("P");
  return poses;
}

void LogRunTotals::add(const StepResult& r, std::chrono::nanoseconds spent) {
  busy += spent;
  worst = std::max(worst, spent);
  for (std::size_t e = 0; e < stats.rejected.size(); ++e) stats.rejected[e] += r.stats.rejected[e];
  stats.pool_full += r.stats.pool_full;
  stats.plugin_errors += r.stats.plugin_errors;
  if (r.changed) ++changes;
}

LogRun::LogRun(std::string tool, std::filesystem::path poses, std::vector<io::LogFrame> frames, std::int64_t period_ns,
               std::size_t issues)
    : tool_(std::move(tool)), poses_(std::move(poses)), frames_(std::move(frames)), period_ns_(period_ns) {
  totals_.input_issues = issues;
}

std::optional<LogRun> LogRun::load(std::string tool, const std::filesystem::path& poses, const CellModel& model,
                                   std::int64_t period_ns) {
  std::vector<io::LogIssue> issues;
  std::vector<std::string> warnings;
  Expected<std::vector<io::LogFrame>> frames = dds::read_recording(poses, issues, warnings);
  if (!frames) {
    std::cerr << tool << ": " << frames.error().message << '\n';
    return std::nullopt;
  }
  for (const std::string& w : warnings) std::cerr << tool << ": warning: " << w << '\n';
  // What the cell refuses is found here, so that it is said with its line.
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
  for (const io::LogIssue& issue : issues) std::cerr << poses.string() << ":" << issue.line << ": " << issue.message << '\n';
  return LogRun(std::move(tool), poses, std::move(*frames), period_ns, issues.size());
}

std::uint64_t LogRun::cycles() const noexcept {
  if (frames_.empty()) return 0;
  // Cycle k runs at t0 + k·P, in integers: no rounding, so a frame is due
  // exactly when t <= that time. The log is in time order (read_pose_log
  // skips a frame going back), so the span is >= 0; as uint64 it holds any
  // two int64 times.
  const std::uint64_t span =
      static_cast<std::uint64_t>(frames_.back().t_ns) - static_cast<std::uint64_t>(frames_.front().t_ns);
  const auto period = static_cast<std::uint64_t>(period_ns_);
  return span / period + (span % period != 0 ? 1 : 0) + 1;
}

void LogRun::run(SceneState& state, const Before& before, const After& after) {
  if (frames_.empty()) return;
  const std::int64_t t0 = frames_.front().t_ns;
  const auto period = static_cast<std::uint64_t>(period_ns_);
  const std::uint64_t n = cycles();
  io::CycleInput input;  // the frames due in the cycle, merged
  std::size_t next_frame = 0;
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::int64_t t = cycle_time(t0, k, period);
    if (before) before(t);
    take_due(poses_, state, frames_, t, next_frame, input, totals_);
    const auto start = std::chrono::steady_clock::now();
    const StepResult r = step(state, input.frame(t));
    totals_.add(r, std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start));
    if (r.stats.plugin_errors > 0 && totals_.first_plugin_error.empty()) {
      const PluginErrorAt& e = r.stats.first_plugin_error;
      totals_.first_plugin_error =
          plugin_error_text(state.model(), e, state.object(e.subject).view.id, state.object(e.object).view.id);
      totals_.first_plugin_error_t_ns = t;
    }
    if (after) after(t, k, r);
  }
}

void LogRun::print_summary() const {
  const std::uint64_t n = cycles();
  const double mean_us =
      std::chrono::duration<double, std::micro>(totals_.busy).count() / static_cast<double>(std::max<std::uint64_t>(n, 1));
  std::cerr << tool_ << ": " << n << " cycles of " << number_text(static_cast<double>(period_ns_) / 1e6) << " ms, "
            << totals_.changes << " with changes, " << totals_.input_issues << " input issues; step() mean "
            << number_text(mean_us) << " us, max "
            << number_text(std::chrono::duration<double, std::micro>(totals_.worst).count()) << " us\n";
  const StepStats& s = totals_.stats;
  if (s.rejected_total() > 0 || s.pool_full > 0 || s.plugin_errors > 0) {
    std::cerr << tool_ << ": the engine refused " << s.rejected_total() << " samples; " << s.pool_full
              << " triplets did not fit capacity.triplets; " << s.plugin_errors << " plugin errors\n";
  }
  if (!totals_.first_plugin_error.empty()) {
    std::cerr << tool_ << ": the first plugin error, at t = "
              << number_text(static_cast<double>(totals_.first_plugin_error_t_ns) / 1e9) << " s: "
              << totals_.first_plugin_error << " (sg plugin-check tests the plugin alone)\n";
  }
}

void AtTimes::until(std::optional<std::int64_t> cycle_ns) {
  while (next_ < times_.size() && (!cycle_ns || times_[next_] < *cycle_ns)) {
    show_(times_[next_]);
    ++next_;
  }
}

}  // namespace sg::tools
