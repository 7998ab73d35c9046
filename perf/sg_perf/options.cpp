#include "options.hpp"

#include <cmath>
#include <cstdint>
#include <string_view>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"

namespace sg::perf {
namespace {

constexpr const char* kDescription = R"(sg-perf: one run, one JSON object (or text) on stdout;
sg-perf --sweep [--out-dir DIR]: N = 4 ... 10000, both modes: CSV, PNG plots;
sg-perf --sweep-moving [--out-dir DIR] [--objects N] [--period-us P]: moving
fraction 0, 1, 10, 50, 100 % at N (1000), all at one period (5000 us).

Runs the engine's step() (the same as sgd's and sg eval's) on a pinned thread
at a fixed period with absolute deadlines, over a synthetic cell of cubes and
cones in towers and rows, with grippers picking and placing them.
Exit status 1: the run failed (e.g. --rt require not granted).)";

// A whole number in [lo, hi], written as any finite number ("80", "80.0").
CLI::Validator whole_number_in(int lo, int hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](const std::string& text) {
        const std::optional<double> x = cli::parse_number(text);
        const bool ok = x && *x == std::floor(*x) && *x >= lo && *x <= hi;
        return ok ? std::string() : "must be a whole number in " + range + ", not '" + text + "'";
      },
      "N in " + range);
}

CLI::Option* add_whole_number_option(CLI::App& app, const std::string& name, int& value, int lo, int hi,
                                     const std::string& help) {
  return app
      .add_option_function<std::string>(
          name, [&value](const std::string& v) { value = static_cast<int>(cli::parse_number(v).value_or(0)); },
          help)
      ->check(whole_number_in(lo, hi));
}

CLI::Option* add_number_option(CLI::App& app, const std::string& name, double& value, double lo, double hi,
                               const std::string& help) {
  return app.add_option(name, value, help)->check(cli::number_in(lo, hi));
}

void add_run_options(CLI::App& app, RunOptions& r) {
  const std::string g = "Run";
  cli::add_count_option(app, "--objects", r.scene.objects, 1, 200'000,
                        "objects (cubes and cones; grippers come on top) (default: 30)")->group(g);
  add_number_option(app, "--moving", r.scene.moving_fraction, 0, 1,
                    "fraction of the objects changed per cycle, 0..1 (default: 0.1)")->option_text("F")->group(g);
  cli::add_count_option(app, "--cycles", r.cycles, 1, 10'000'000, "measured cycles (default: 2000)")
      ->option_text("C")->group(g);
  cli::add_count_option(app, "--warmup", r.warmup, 1, 10'000'000, "cycles before measuring, free-running (default: 100)")
      ->option_text("W")->group(g);
  cli::add_count_option(app, "--period-us", r.period_us, 10, 10'000'000, "cycle period, microseconds (default: 1000)")
      ->option_text("P")->group(g);
  cli::add_choice_option(app, "--mode", r.mode,
                         {{"incremental", EvaluationMode::kIncremental}, {"naive", EvaluationMode::kNaive}},
                         "incremental (the product) or naive (the thesis algorithm: every object, every pair, "
                         "every cycle) (default: incremental)")->group(g);
  app.add_flag("--load", r.load, "a busy-loop thread pinned to the other core")->group(g);
  cli::add_choice_option(app, "--format", r.format, {{"json", OutputFormat::kJson}, {"text", OutputFormat::kText}},
                         "output format (default: json)")->group(g);
  app.add_option("--samples", r.samples_file,
                 "also write each measured cycle's compute and wake-up times (us) to FILE, tab-separated")
      ->option_text("FILE")->group(g);
  app.add_flag("--print-graph", r.print_graph, "print the final graph on stderr, one triplet a line")->group(g);
}

void add_realtime_options(CLI::App& app, rt::RealtimeRequest& rt) {
  const std::string g = "Real time";
  cli::add_choice_option(app, "--rt", rt.policy,
                         {{"off", rt::Policy::kOff}, {"try", rt::Policy::kTry}, {"require", rt::Policy::kRequire}},
                         "SCHED_FIFO, mlockall, pinning: off, try or require (default: try)")->group(g);
  add_whole_number_option(app, "--cpu", rt.cpu, -1, 1023, "pin the cycle thread to CPU K; -1: no pinning (default: 1)")
      ->option_text("K")->group(g);
  add_whole_number_option(app, "--priority", rt.priority, 1, 99, "SCHED_FIFO priority 1..99 (default: 80)")
      ->option_text("P")->group(g);
}

void add_scene_options(CLI::App& app, SceneOptions& s) {
  const std::string g = "Scene";
  cli::add_count_option(app, "--seed", s.seed, 0, UINT64_MAX, "every pose follows from it (default: 1)")
      ->option_text("S")->group(g);
  add_number_option(app, "--noise-pos", s.noise_pos_m, 0, 0.1, "Gaussian position noise, std dev in metres (default: 0)")
      ->option_text("M")->group(g);
  add_number_option(app, "--noise-rot", s.noise_rot_rad, 0, 1, "Gaussian rotation noise, std dev in radians (default: 0)")
      ->option_text("RAD")->group(g);
  add_number_option(app, "--cones", s.cone_fraction, 0, 1, "fraction of cones among the objects (default: 0.25)")
      ->option_text("F")->group(g);
  cli::add_count_option(app, "--per-gripper", s.objects_per_gripper, 1, 1'000'000,
                        "objects per gripper (at least one gripper) (default: 50)")->option_text("K")->group(g);
  add_number_option(app, "--close-to", s.close_to_m, 0, 0.1, "enable close_to at M metres (0: off, the thesis) (default: 0)")
      ->option_text("M")->group(g);
  app.add_flag("--immediate", s.immediate,
               "the thesis cell's rules decided at once: without its declared noise (so no pose filter) and its dwell")
      ->group(g);
  cli::add_choice_option(app, "--frame", s.frame, {{"full", FrameContent::kFull}, {"delta", FrameContent::kDelta}},
                         "full (every object each cycle) or delta (only what moved) (default: full)")->group(g);
}

void add_sweep_options(CLI::App& app, Options& o) {
  const std::string g = "Sweep";
  CLI::Option* objects = app.add_flag_callback("--sweep", [&o] { o.sweep = SweepKind::kObjects; },
                                               "N = 4 ... 10000 objects, both modes: CSV and PNG plots in --out-dir");
  CLI::Option* moving = app.add_flag_callback("--sweep-moving", [&o] { o.sweep = SweepKind::kMoving; },
                                              "moving fraction 0, 1, 10, 50, 100 % at --objects (default here: "
                                              "1000), all at --period-us (default here: 5000)");
  objects->excludes(moving)->group(g);
  moving->group(g);
  app.add_option("--out-dir", o.out_dir, "where --sweep / --sweep-moving write (default: sg-perf-sweep)")
      ->option_text("DIR")->group(g);
  add_number_option(app, "--budget-s", o.sweep_budget_s, 0.1, 3600, "wall time aimed at per sweep run (default: 8)")
      ->option_text("S")->group(g);
  add_number_option(app, "--naive-cut-s", o.naive_cut_s, 0.001, 3600,
                    "cut naive runs whose cycle would take longer (default: 2)")->option_text("S")->group(g);
}

}  // namespace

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

std::variant<Options, int> parse_options(int argc, const char* const* argv) {
  Options o;
  cli::CommandLine line("sg-perf", kDescription);
  CLI::App& app = line.app();
  add_run_options(app, o.run);
  add_realtime_options(app, o.run.realtime);
  add_scene_options(app, o.run.scene);
  add_sweep_options(app, o);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->count() == 0) continue;
    for (const std::string& name : opt->get_lnames()) o.given.insert("--" + name);
  }
  return o;
}

}  // namespace sg::perf
