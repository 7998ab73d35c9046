#include "options.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <string_view>

namespace sg::perf {
namespace {

std::optional<double> to_number(std::string_view text) {
  if (text.empty()) return std::nullopt;
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string show(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::optional<std::uint64_t> to_count(std::string_view text) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

}  // namespace

const char* usage_text() noexcept {
  return R"(usage: sg-perf [options]            one run, one JSON object (or text) on stdout
       sg-perf --sweep [--out-dir DIR] N = 4 ... 10000, both modes: CSV, PNG plots
       sg-perf --sweep-moving [--out-dir DIR] [--objects N] [--period-us P]
                                      moving fraction 0, 1, 10, 50, 100 % at N
                                      (1000), all at one period (5000 us)

Runs the engine's step() (the same as sgd's and sg eval's) on a pinned thread
at a fixed period with absolute deadlines, over a synthetic cell of cubes and
cones in towers and rows, with grippers picking and placing them.

Run:
  --objects N          objects (cubes and cones; grippers come on top)  [30]
  --moving F           fraction of the objects changed per cycle, 0..1   [0.1]
  --cycles C           measured cycles                                   [2000]
  --warmup W           cycles before measuring, free-running             [100]
  --period-us P        cycle period, microseconds                        [1000]
  --mode M             incremental (the product) | naive (the thesis
                       algorithm: every object, every pair, every cycle) [incremental]
  --load               a busy-loop thread pinned to the other core
  --format F           json | text                                       [json]
  --samples FILE       also write each measured cycle's compute and
                       wake-up times (us) to FILE, tab-separated
  --print-graph        print the final graph on stderr, one triplet a line
Real time:
  --rt P               off | try | require (SCHED_FIFO, mlockall, pinning) [try]
  --cpu K              pin the cycle thread to CPU K; -1: no pinning     [1]
  --priority P         SCHED_FIFO priority 1..99                         [80]
Scene:
  --seed S             every pose follows from it                        [1]
  --noise-pos M        Gaussian position noise, std dev in metres        [0]
  --noise-rot RAD      Gaussian rotation noise, std dev in radians       [0]
  --cones F            fraction of cones among the objects               [0.25]
  --per-gripper K      objects per gripper (at least one gripper)        [50]
  --close-to M         enable close_to at M metres (0: off, the thesis)  [0]
  --immediate          the thesis cell's rules decided at once: without its
                       declared noise (so no pose filter) and its dwell
  --frame K            full (every object each cycle) | delta (only
                       what moved)                                       [full]
Sweep:
  --out-dir DIR        where --sweep / --sweep-moving write              [sg-perf-sweep]
  --budget-s S         wall time aimed at per sweep run                  [8]
  --naive-cut-s S      cut naive runs whose cycle would take longer      [2]
  --help               this text

Exit: 0 ok, 1 the run failed (e.g. --rt require not granted), 2 bad arguments.
)";
}

const char* to_string(EvaluationMode mode) noexcept {
  return mode == EvaluationMode::kNaive ? "naive" : "incremental";
}

const char* to_string(rt::Policy policy) noexcept {
  switch (policy) {
    case rt::Policy::kOff: return "off";
    case rt::Policy::kTry: return "try";
    case rt::Policy::kRequire: return "require";
  }
  return "?";
}

std::variant<Options, UsageError> parse_options(int argc, const char* const* argv) {
  Options o;
  RunOptions& r = o.run;
  SceneOptions& s = r.scene;
  std::optional<std::string> error;

  // A flag that takes a number in [lo, hi].
  const auto number = [&](double& out, double lo, double hi) {
    return [&out, lo, hi](std::string_view flag, std::string_view v) -> std::optional<std::string> {
      const std::optional<double> x = to_number(v);
      if (!x || *x < lo || *x > hi) {
        return std::string(flag) + ": expected a number in [" + show(lo) + ", " + show(hi) + "], got '" +
               std::string(v) + "'";
      }
      out = *x;
      return std::nullopt;
    };
  };
  const auto count = [&](auto& out, std::uint64_t lo, std::uint64_t hi) {
    return [&out, lo, hi](std::string_view flag, std::string_view v) -> std::optional<std::string> {
      const std::optional<std::uint64_t> x = to_count(v);
      if (!x || *x < lo || *x > hi) {
        return std::string(flag) + ": expected a whole number in [" + std::to_string(lo) + ", " +
               std::to_string(hi) + "], got '" + std::string(v) + "'";
      }
      out = static_cast<std::remove_reference_t<decltype(out)>>(*x);
      return std::nullopt;
    };
  };
  double cpu = 1, priority = 80;

  using Handler = std::function<std::optional<std::string>(std::string_view, std::string_view)>;
  const std::map<std::string_view, Handler> with_value = {
      {"--objects", count(s.objects, 1, 200'000)},
      {"--moving", number(s.moving_fraction, 0, 1)},
      {"--cycles", count(r.cycles, 1, 10'000'000)},
      {"--warmup", count(r.warmup, 1, 10'000'000)},
      {"--period-us", count(r.period_us, 10, 10'000'000)},
      {"--seed", count(s.seed, 0, UINT64_MAX)},
      {"--noise-pos", number(s.noise_pos_m, 0, 0.1)},
      {"--noise-rot", number(s.noise_rot_rad, 0, 1)},
      {"--cones", number(s.cone_fraction, 0, 1)},
      {"--per-gripper", count(s.objects_per_gripper, 1, 1'000'000)},
      {"--close-to", number(s.close_to_m, 0, 0.1)},
      {"--cpu", number(cpu, -1, 1023)},
      {"--priority", number(priority, 1, 99)},
      {"--budget-s", number(o.sweep_budget_s, 0.1, 3600)},
      {"--naive-cut-s", number(o.naive_cut_s, 0.001, 3600)},
      {"--mode",
       [&](std::string_view flag, std::string_view v) -> std::optional<std::string> {
         if (v == "incremental") r.mode = EvaluationMode::kIncremental;
         else if (v == "naive") r.mode = EvaluationMode::kNaive;
         else return std::string(flag) + ": expected incremental or naive, got '" + std::string(v) + "'";
         return std::nullopt;
       }},
      {"--format",
       [&](std::string_view flag, std::string_view v) -> std::optional<std::string> {
         if (v == "json") r.format = OutputFormat::kJson;
         else if (v == "text") r.format = OutputFormat::kText;
         else return std::string(flag) + ": expected json or text, got '" + std::string(v) + "'";
         return std::nullopt;
       }},
      {"--frame",
       [&](std::string_view flag, std::string_view v) -> std::optional<std::string> {
         if (v == "full") s.frame = FrameContent::kFull;
         else if (v == "delta") s.frame = FrameContent::kDelta;
         else return std::string(flag) + ": expected full or delta, got '" + std::string(v) + "'";
         return std::nullopt;
       }},
      {"--rt",
       [&](std::string_view flag, std::string_view v) -> std::optional<std::string> {
         const std::optional<rt::Policy> p = rt::parse_policy(v);
         if (!p) return std::string(flag) + ": expected off, try or require, got '" + std::string(v) + "'";
         r.realtime.policy = *p;
         return std::nullopt;
       }},
      {"--samples",
       [&](std::string_view, std::string_view v) -> std::optional<std::string> {
         r.samples_file = std::filesystem::path(v);
         return std::nullopt;
       }},
      {"--out-dir",
       [&](std::string_view, std::string_view v) -> std::optional<std::string> {
         o.out_dir = std::filesystem::path(v);
         return std::nullopt;
       }},
  };

  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    o.given.emplace(arg);
    if (arg == "--help" || arg == "-h") {
      o.help = true;
    } else if (arg == "--print-graph") {
      r.print_graph = true;
    } else if (arg == "--load") {
      r.load = true;
    } else if (arg == "--immediate") {
      s.immediate = true;
    } else if (arg == "--sweep") {
      o.sweep = SweepKind::kObjects;
    } else if (arg == "--sweep-moving") {
      o.sweep = SweepKind::kMoving;
    } else if (const auto h = with_value.find(arg); h != with_value.end()) {
      if (i + 1 >= argc) return UsageError{std::string(arg) + ": missing value"};
      if (std::optional<std::string> e = h->second(arg, argv[++i])) return UsageError{*e};
    } else {
      return UsageError{"unknown argument '" + std::string(arg) + "' (see --help)"};
    }
  }
  if (cpu != std::floor(cpu) || priority != std::floor(priority)) {
    return UsageError{"--cpu and --priority take whole numbers"};
  }
  r.realtime.cpu = static_cast<int>(cpu);
  r.realtime.priority = static_cast<int>(priority);
  return o;
}

}  // namespace sg::perf
