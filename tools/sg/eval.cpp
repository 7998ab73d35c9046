// sg eval: runs the engine over a pose log, offline and deterministic
// (SPEC §6). Cycles at t0 + k·P; each consumes the newest pose of every
// object among the frames with t <= its time.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "cell_input.hpp"
#include "cli.hpp"
#include "graph_format.hpp"
#include "pose_log.hpp"
#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"
#include "sg/suggest.hpp"

namespace sg::tools {
namespace {

constexpr const char* kUsage = R"(usage: sg eval [--config CELL.toml] --poses LOG.jsonl [--period-ms P]
               [--at T1,T2,...] [--format text|json]

Runs the scene-graph engine over a pose log (JSON Lines, SPEC §5), offline and
deterministic: cycles at t0 + k*P (t0 = the first frame's time), each taking
the newest pose of every object with t <= the cycle's time.

  --config CELL.toml  the cell (types, plugins, thresholds, tables);
                      default: the thesis cell, config/thesis_cell.toml
  --poses LOG.jsonl   the pose log to evaluate
  --period-ms P       the cycle period; default: the cell's [cell].period_ms
  --at T1,T2,...      print the whole graph as it stood after the last cycle
                      at or before each time, instead of the changes
  --format text|json  text (default): 't=1.010 + (a, rel, b)' lines, or with
                      --at a 't=1.000' line and one '(a, rel, b)' line per
                      triplet; json: one JSON object per line

Bad frames and objects in the log are reported on stderr with their line and
skipped. Exit 0 on success, 2 on bad arguments, a bad config or an unreadable
file.
)";

struct Options {
  std::filesystem::path config;
  std::filesystem::path poses;
  std::optional<double> period_ms;
  std::vector<double> at;
  bool has_at = false;
  io::Format format = io::Format::kText;
};

int usage_error(const std::string& message) {
  std::cerr << "sg eval: " << message << "\n(run 'sg eval --help' for the options)\n";
  return cli::kExitBadInput;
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
      opt.period_ms = cli::parse_number(*v);
      if (!opt.period_ms || *opt.period_ms <= 0) return usage_error("--period-ms needs a positive number");
    } else if (a == "--at") {
      const auto list = cli::parse_number_list(*v);
      if (!list) return usage_error("--at needs comma-separated times in seconds, e.g. --at 1,11.5");
      opt.at = *list;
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
  std::vector<io::LogIssue> issues;
  Expected<std::vector<io::LogFrame>> frames = io::read_pose_log(opt.poses, issues);
  if (!frames) {
    std::cerr << "sg eval: " << frames.error().message << '\n';
    return cli::kExitBadInput;
  }

  // What the cell refuses, found here so that it is reported with its line.
  io::CellInputCheck cell_input(*model);
  for (io::LogFrame& f : *frames) {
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
    std::sort(opt.at.begin(), opt.at.end());
    return cli::kExitOk;
  }

  SceneState state(*model);
  const double period = opt.period_ms ? *opt.period_ms / 1000.0 : model->config().period_s;
  const double t0 = frames->front().t;
  const double t_end = frames->back().t;
  // Cycle k runs at t0 + k·P; a frame is due when t <= that time (with a
  // tolerance for the rounding of k·P, far below any period).
  const double tolerance = period * 1e-6;
  const auto cycles = static_cast<std::uint64_t>(std::floor((t_end - t0) / period + 1e-6)) + 1;

  std::vector<double> at = opt.at;
  std::sort(at.begin(), at.end());
  std::size_t next_at = 0;
  std::vector<Triplet> graph;
  auto print_graph_until = [&](double cycle_time) {
    // Every requested time before this cycle sees the graph as it is now.
    while (next_at < at.size() && at[next_at] + tolerance < cycle_time) {
      graph.clear();
      state.snapshot(graph);
      io::write_graph(std::cout, opt.format, at[next_at], io::named(*model, state, graph));
      ++next_at;
    }
  };

  std::vector<io::LogObject> latest;  // newest pose per object, since the last cycle
  std::unordered_map<std::string, std::size_t> latest_slot;
  std::vector<PoseSample> samples;
  std::vector<Triplet> added, removed;
  std::size_t next_frame = 0;
  std::chrono::nanoseconds busy{0}, worst{0};
  std::uint64_t changes = 0;
  StepStats totals;
  for (std::uint64_t k = 0; k < cycles; ++k) {
    const double t = t0 + static_cast<double>(k) * period;
    if (opt.has_at) print_graph_until(t);
    latest.clear();
    latest_slot.clear();
    for (; next_frame < frames->size() && (*frames)[next_frame].t <= t + tolerance; ++next_frame) {
      for (const io::LogObject& o : (*frames)[next_frame].objects) {
        const auto [it, fresh] = latest_slot.emplace(o.id, latest.size());
        if (fresh) {
          latest.push_back(o);
        } else {
          latest[it->second] = o;
        }
      }
    }
    samples.clear();
    for (const io::LogObject& o : latest) {
      samples.push_back(PoseSample{o.id, o.type, o.p, o.q, o.closed});
    }
    const auto start = std::chrono::steady_clock::now();
    const StepResult r = step(*model, state, PoseFrame{t, samples});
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
  if (opt.has_at) print_graph_until(std::numeric_limits<double>::infinity());

  const double mean_us = std::chrono::duration<double, std::micro>(busy).count() / static_cast<double>(cycles);
  std::cerr << "sg eval: " << cycles << " cycles of " << period * 1000 << " ms, " << changes << " with changes, "
            << issues.size() << " input issues; step() mean " << mean_us << " us, max "
            << std::chrono::duration<double, std::micro>(worst).count() << " us\n";
  if (totals.rejected_total() > 0 || totals.pool_full > 0 || totals.plugin_errors > 0) {
    std::cerr << "sg eval: the engine refused " << totals.rejected_total() << " samples; " << totals.pool_full
              << " triplets did not fit capacity.triplets; " << totals.plugin_errors << " plugin errors\n";
  }
  return cli::kExitOk;
}

}  // namespace sg::tools
