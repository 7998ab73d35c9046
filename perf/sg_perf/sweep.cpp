#include "sweep.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "report.hpp"
#include "sg/number_text.hpp"

namespace sg::perf {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Plan {
  EvaluationMode mode = EvaluationMode::kIncremental;
  std::uint32_t objects = 0;
  double moving = 0;
  std::uint32_t cycles = 0, warmup = 0, period_us = 0;
  double timeout_s = 0;
  std::filesystem::path samples;  // empty: none
};

struct Outcome {
  Plan plan;
  std::string status = "ok";  // or why it was cut or failed
  Json figures;               // the child's JSON object when ok
  double wall_s = 0;
};

// The flags every run of a sweep shares, from the sweep's own command line.
std::vector<std::string> common_flags(const RunOptions& r) {
  const SceneOptions& s = r.scene;
  std::vector<std::string> a = {
      "--seed", std::to_string(s.seed), "--rt", to_string(r.realtime.policy), "--cpu",
      std::to_string(r.realtime.cpu), "--priority", std::to_string(r.realtime.priority), "--cones",
      number_text(s.cone_fraction, 17), "--per-gripper", std::to_string(s.objects_per_gripper), "--frame",
      s.frame == FrameContent::kFull ? "full" : "delta"};
  const auto number = [&a](const char* flag, double v) {
    if (v > 0) a.insert(a.end(), {flag, number_text(v, 17)});
  };
  number("--noise-pos", s.noise_pos_m);
  number("--noise-rot", s.noise_rot_rad);
  number("--close-to", s.close_to_m);
  if (r.load) a.emplace_back("--load");
  if (s.immediate) a.emplace_back("--immediate");
  return a;
}

std::string run_name(const Plan& p) {
  std::ostringstream s;
  s << to_string(p.mode) << "_n" << p.objects << "_f" << std::lround(p.moving * 1000);
  return s.str();
}

// Runs this executable once with `plan`, its JSON on a pipe, its stderr in
// the log directory; killed past the plan's timeout.
Outcome run_child(const Plan& plan, const RunOptions& base, const std::filesystem::path& log_dir) {
  Outcome out{plan, "ok", {}, 0};
  std::vector<std::string> args = {"sg-perf",   "--objects",   std::to_string(plan.objects),
                                   "--moving",  number_text(plan.moving, 17),  "--cycles",
                                   std::to_string(plan.cycles), "--warmup", std::to_string(plan.warmup),
                                   "--period-us", std::to_string(plan.period_us), "--mode",
                                   to_string(plan.mode), "--format", "json"};
  for (std::string& f : common_flags(base)) args.push_back(std::move(f));
  if (!plan.samples.empty()) args.insert(args.end(), {"--samples", plan.samples.string()});
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err_file = (log_dir / (run_name(plan) + ".stderr")).string();

  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) {
    out.status = "failed: pipe()";
    return out;
  }
  const Clock::time_point begin = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fd[1], STDOUT_FILENO);
    const int err = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (err >= 0) dup2(err, STDERR_FILENO);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  if (pid < 0) {
    close(pipe_fd[0]);
    out.status = "failed: fork()";
    return out;
  }
  std::string text;
  bool killed = false;
  const Clock::time_point deadline = begin + std::chrono::milliseconds(static_cast<long>(plan.timeout_s * 1000));
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) {
      kill(pid, SIGKILL);
      killed = true;
      break;
    }
    pollfd p{pipe_fd[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(std::min<long>(left, 1000))) <= 0) continue;
    char buffer[4096];
    const ssize_t n = read(pipe_fd[0], buffer, sizeof buffer);
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  out.wall_s = std::chrono::duration<double>(Clock::now() - begin).count();
  if (killed) {
    out.status = "killed after " + std::to_string(static_cast<int>(plan.timeout_s)) + " s";
  } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    out.status = "failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ", see " +
                 err_file + ")";
  } else {
    try {
      out.figures = Json::parse(text);
    } catch (const Json::exception& e) {
      out.status = std::string("failed: unreadable JSON: ") + e.what();
    }
  }
  return out;
}

double figure(const Outcome& o, const char* group, const char* key) {
  const Json& j = o.figures;
  if (!j.contains(group) || !j[group].contains(key) || !j[group][key].is_number()) return NAN;
  return j[group][key].get<double>();
}

std::string field(const Json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return "";
  if (j[key].is_string()) return j[key].get<std::string>();
  return j[key].dump();
}

void write_csv(const std::vector<Outcome>& runs, const std::filesystem::path& file) {
  std::ofstream out(file);
  out << "mode,objects,grippers,moving_fraction,cycles,warmup,period_us,"
         "compute_p50_us,compute_p99_us,compute_p999_us,compute_max_us,compute_mean_us,"
         "wakeup_p50_us,wakeup_p99_us,wakeup_p999_us,wakeup_max_us,overruns,allocations,minor_faults,"
         "triplets,graph_hash,changed_per_cycle,pairs_per_cycle,evaluations_per_cycle,"
         "sched_fifo,mlocked,cpu,load,kernel,status\n";
  for (const Outcome& o : runs) {
    const Json& j = o.figures;
    out << to_string(o.plan.mode) << ',' << o.plan.objects << ',' << field(j, "grippers") << ',' << o.plan.moving
        << ',' << o.plan.cycles << ',' << o.plan.warmup << ',' << o.plan.period_us;
    for (const char* group : {"compute_us", "wakeup_us"}) {
      for (const char* key : {"p50", "p99", "p999", "max", "mean"}) {
        if (std::string(group) == "wakeup_us" && std::string(key) == "mean") continue;
        const double v = figure(o, group, key);
        out << ',';
        if (!std::isnan(v)) out << v;
      }
    }
    out << ',' << field(j, "overruns") << ',' << field(j, "allocations") << ',' << field(j, "minor_faults") << ','
        << field(j, "triplets") << ',' << field(j, "graph_hash");
    for (const char* key : {"changed_objects", "candidate_pairs", "evaluations"}) {
      const double v = figure(o, "per_cycle", key);
      out << ',';
      if (!std::isnan(v)) out << v;
    }
    const Json rt = j.contains("rt") ? j["rt"] : Json::object();
    out << ',' << field(rt, "sched_fifo") << ',' << field(rt, "mlocked") << ',' << field(rt, "cpu") << ','
        << field(j, "load") << ',' << (j.contains("machine") ? field(j["machine"], "kernel") : "") << ",\""
        << o.status << "\"\n";
  }
}

// Whitespace-separated columns for gnuplot: x, compute p50, p99, changed objects per cycle.
void write_dat(const std::vector<Outcome>& runs, EvaluationMode mode, bool x_is_moving,
               const std::filesystem::path& file) {
  std::ofstream out(file);
  out << "# " << (x_is_moving ? "moving_fraction" : "objects")
      << " compute_p50_us compute_p99_us changed_per_cycle evaluations_per_cycle\n";
  for (const Outcome& o : runs) {
    if (o.plan.mode != mode || o.status != "ok") continue;
    if (x_is_moving) {
      out << o.plan.moving * 100;
    } else {
      out << o.plan.objects;
    }
    out << ' ' << figure(o, "compute_us", "p50") << ' ' << figure(o, "compute_us", "p99") << ' '
        << figure(o, "per_cycle", "changed_objects") << ' ' << figure(o, "per_cycle", "evaluations") << '\n';
  }
}

// Log-spaced bins (20 a decade) of a samples file's two columns.
bool write_histogram(const std::filesystem::path& samples, const std::filesystem::path& file) {
  std::ifstream in(samples);
  if (!in) return false;
  constexpr int kPerDecade = 20, kLowDecade = -1, kHighDecade = 7;  // 0.1 us .. 10 s
  constexpr int kBins = (kHighDecade - kLowDecade) * kPerDecade;
  std::vector<std::uint64_t> compute(kBins, 0), wakeup(kBins, 0);
  const auto bin = [](double us) {
    const double b = std::floor((std::log10(std::max(us, 1e-1)) - kLowDecade) * kPerDecade);
    return static_cast<int>(std::clamp(b, 0.0, static_cast<double>(kBins - 1)));
  };
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double c = 0, w = 0;
    if (s >> c >> w) {
      ++compute[bin(c)];
      ++wakeup[bin(w)];
    }
  }
  std::ofstream out(file);
  out << "# lo_us hi_us compute_cycles wakeup_cycles\n";
  for (int b = 0; b < kBins; ++b) {
    if (compute[b] == 0 && wakeup[b] == 0) continue;
    const double lo = std::pow(10.0, kLowDecade + static_cast<double>(b) / kPerDecade);
    const double hi = std::pow(10.0, kLowDecade + static_cast<double>(b + 1) / kPerDecade);
    out << lo << ' ' << hi << ' ' << compute[b] << ' ' << wakeup[b] << '\n';
  }
  return true;
}

bool plot(const std::filesystem::path& dir, const std::string& script_name, const std::string& script) {
  {
    std::ofstream out(dir / script_name);
    out << script;
  }
  const std::string command = "cd '" + dir.string() + "' && gnuplot '" + script_name + "'";
  if (std::system(command.c_str()) != 0) {
    std::cerr << "sg-perf: gnuplot failed on " << (dir / script_name).string()
              << " (is gnuplot installed? scripts/install-deps installs gnuplot-nox)\n";
    return false;
  }
  return true;
}

std::string machine_line(const Machine& m) {
  return std::to_string(m.cpus) + " cpus, " + m.cpu_model + ", kernel " + m.kernel;
}

void progress(std::size_t i, std::size_t n, const Outcome& o) {
  (void)std::fprintf(stderr, "[%2zu/%zu] %-11s N=%-5u moving %5.1f %%  ", i, n, to_string(o.plan.mode), o.plan.objects,
                     o.plan.moving * 100);
  if (o.status == "ok") {
    (void)std::fprintf(stderr,
                       "compute p50 %9.1f us  p99 %9.1f us  wake-up p99 %7.1f us  (%u cycles @ %u us, %.1f s)\n",
                       figure(o, "compute_us", "p50"), figure(o, "compute_us", "p99"), figure(o, "wakeup_us", "p99"),
                       o.plan.cycles, o.plan.period_us, o.wall_s);
  } else {
    (void)std::fprintf(stderr, "%s\n", o.status.c_str());
  }
}

// Cycles, warm-up and period for a run whose cycle is expected to take
// `mean_s` (p99 `p99_s`): the period above the p99, the run near the budget.
void size_plan(Plan& p, const Options& o, double mean_s, double p99_s) {
  const double floor_us = o.run.period_us;
  const double period_us = std::max(floor_us, std::ceil(1.5 * p99_s * 1e6 / 1000.0) * 1000.0);
  p.period_us = static_cast<std::uint32_t>(period_us);
  const double per_cycle_s = std::max(period_us * 1e-6, mean_s);
  p.cycles = static_cast<std::uint32_t>(std::clamp(o.sweep_budget_s / per_cycle_s, 20.0, static_cast<double>(o.run.cycles)));
  // At least 100 warm-up cycles, unless a cycle takes so long that one pass
  // over the whole scene (and a few more) has to do.
  p.warmup = static_cast<std::uint32_t>(std::clamp(2.0 / std::max(mean_s, 1e-9), 3.0, 100.0));
  if (mean_s < 0.005) p.warmup = std::max<std::uint32_t>(p.warmup, 100);
  p.timeout_s = 60 + 4 * (p.cycles + p.warmup) * std::max(per_cycle_s, 1.5 * p99_s);
}

}  // namespace

int run_object_sweep(const Options& o) {
  const std::vector<std::uint32_t> sizes = {4, 10, 30, 100, 300, 1000, 3000, 10000};
  const std::uint32_t representative = 1000;
  const double moving = o.was_given("--moving") ? o.run.scene.moving_fraction : 0.1;
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir / "logs", ec);
  if (ec) {
    std::cerr << "sg-perf: cannot create " << o.out_dir.string() << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  const Machine machine = this_machine();
  std::cerr << "sg-perf --sweep: N = 4 ... 10000, both modes, " << moving * 100 << " % moving; "
            << machine_line(machine) << "\n";

  std::vector<Outcome> runs;
  const std::size_t total = sizes.size() * 2;
  std::string naive_cut;
  for (const EvaluationMode mode : {EvaluationMode::kIncremental, EvaluationMode::kNaive}) {
    const double exponent = mode == EvaluationMode::kNaive ? 2.0 : 1.0;
    double mean_s = 20e-6, p99_s = 100e-6;  // a guess for the first, smallest run
    std::uint32_t previous = 0;
    for (const std::uint32_t n : sizes) {
      Plan plan;
      plan.mode = mode;
      plan.objects = n;
      plan.moving = moving;
      const double grow = previous == 0 ? 1.0 : std::pow(static_cast<double>(n) / previous, exponent);
      const double expected_mean = mean_s * grow, expected_p99 = p99_s * grow;
      if (mode == EvaluationMode::kNaive && expected_mean > o.naive_cut_s) {
        Outcome cut{plan, "", {}, 0};
        std::ostringstream why;
        why.precision(2);
        why << "cut: a naive cycle would take about " << expected_mean << " s (> " << o.naive_cut_s << " s)";
        cut.status = why.str();
        if (naive_cut.empty()) naive_cut = "naive cut from N = " + std::to_string(n);
        runs.push_back(cut);
        progress(runs.size(), total, cut);
        continue;
      }
      size_plan(plan, o, expected_mean, expected_p99);
      if (n == representative && mode == EvaluationMode::kIncremental) {
        plan.samples = std::filesystem::absolute(o.out_dir / "samples_incremental_1000.tsv");
      }
      Outcome run = run_child(plan, o.run, o.out_dir / "logs");
      runs.push_back(run);
      progress(runs.size(), total, run);
      if (run.status == "ok") {
        mean_s = std::max(figure(run, "compute_us", "mean") * 1e-6, 1e-7);
        p99_s = std::max(figure(run, "compute_us", "p99") * 1e-6, 1e-7);
        previous = n;
      } else {
        mean_s *= grow;
        p99_s *= grow;
        previous = n;
      }
    }
  }

  write_csv(runs, o.out_dir / "sweep.csv");
  write_dat(runs, EvaluationMode::kIncremental, false, o.out_dir / "sweep_incremental.dat");
  write_dat(runs, EvaluationMode::kNaive, false, o.out_dir / "sweep_naive.dat");
  const bool histogram = write_histogram(o.out_dir / "samples_incremental_1000.tsv", o.out_dir / "histogram.dat");

  std::ostringstream title;
  title << "sg step() compute time per cycle, " << moving * 100 << " % of objects moving"
        << (naive_cut.empty() ? "" : " (" + naive_cut + ")") << "\\n" << machine_line(machine);
  const std::string sweep_plot =
      "set terminal pngcairo size 1000,650 font ',10'\n"
      "set output 'compute_vs_objects.png'\n"
      "set title \"" + title.str() + "\" noenhanced\n"
      "set logscale xy\n"
      "set xlabel 'objects N (cubes and cones; grippers besides, one per 50)'\n"
      "set ylabel 'compute time per cycle (us)'\n"
      "set format y '10^{%L}'\n"
      "set grid xtics ytics mxtics mytics\n"
      "set key bottom right box opaque\n"
      "set xrange [3:15000]\n"
      "plot 'sweep_incremental.dat' using 1:2 with linespoints lw 2 pt 7 lc rgb '#1f77b4' title 'incremental p50', \\\n"
      "     'sweep_incremental.dat' using 1:3 with linespoints lw 2 pt 5 dt 2 lc rgb '#1f77b4' title 'incremental p99', \\\n"
      "     'sweep_naive.dat' using 1:2 with linespoints lw 2 pt 7 lc rgb '#d62728' title 'naive p50', \\\n"
      "     'sweep_naive.dat' using 1:3 with linespoints lw 2 pt 5 dt 2 lc rgb '#d62728' title 'naive p99', \\\n"
      "     1000 with lines lc rgb '#888888' dt 3 title 'target p99 at N = 1000: 1 ms', \\\n"
      "     10 with lines lc rgb '#2ca02c' dt 3 title 'target p50 at N = 4: 10 us'\n";
  bool plotted = plot(o.out_dir, "compute_vs_objects.gp", sweep_plot);
  if (histogram) {
    std::string rt_line;
    for (const Outcome& r : runs) {
      if (r.plan.mode == EvaluationMode::kIncremental && r.plan.objects == representative && r.status == "ok") {
        const Json& rt = r.figures["rt"];
        rt_line = std::string(rt.value("sched_fifo", false) ? "SCHED_FIFO " + std::to_string(rt.value("priority", 0))
                                                            : "no SCHED_FIFO") +
                  (rt.value("mlocked", false) ? ", mlockall" : ", not locked") + ", cpu " +
                  std::to_string(rt.value("cpu", -1)) + ", period " + std::to_string(r.plan.period_us) + " us, " +
                  std::to_string(r.plan.cycles) + " cycles" + (o.run.load ? ", busy load on the other core" : "");
      }
    }
    const std::string histogram_plot =
        "set terminal pngcairo size 1100,500 font ',10'\n"
        "set output 'latency_histogram.png'\n"
        "set multiplot layout 1,2 title \"incremental, N = 1000, " + std::to_string(std::lround(moving * 100)) +
        " % moving: " + rt_line + "\\nkernel " + machine.kernel + " (no real-time kernel; a shared VM)\" noenhanced\n"
        "set logscale x\n"
        "set logscale y\n"
        "set yrange [0.8:*]\n"
        "set style fill solid 0.6 border -1\n"
        "set grid\n"
        "set ylabel 'cycles'\n"
        "set xlabel 'step() compute time (us)'\n"
        "plot 'histogram.dat' using (sqrt($1*$2)):($3 > 0 ? $3 : 1/0):($2-$1) with boxes lc rgb '#1f77b4' notitle\n"
        "set xlabel 'wake-up latency: wake-up minus deadline (us)'\n"
        "plot 'histogram.dat' using (sqrt($1*$2)):($4 > 0 ? $4 : 1/0):($2-$1) with boxes lc rgb '#ff7f0e' notitle\n"
        "unset multiplot\n";
    plotted = plot(o.out_dir, "latency_histogram.gp", histogram_plot) && plotted;
  }

  // A summary: both modes side by side.
  std::printf("%7s  %14s %14s  %14s %14s  %10s\n", "objects", "incr p50 us", "incr p99 us", "naive p50 us",
              "naive p99 us", "naive/incr");
  for (const std::uint32_t n : sizes) {
    const Outcome* inc = nullptr;
    const Outcome* nai = nullptr;
    for (const Outcome& r : runs) {
      if (r.plan.objects != n || r.status != "ok") continue;
      (r.plan.mode == EvaluationMode::kNaive ? nai : inc) = &r;
    }
    const auto cell = [](const Outcome* r, const char* key) {
      return r == nullptr ? NAN : figure(*r, "compute_us", key);
    };
    std::printf("%7u  %14.1f %14.1f  %14.1f %14.1f  %10.1f\n", n, cell(inc, "p50"), cell(inc, "p99"),
                cell(nai, "p50"), cell(nai, "p99"), cell(nai, "p50") / cell(inc, "p50"));
  }
  std::cerr << "sg-perf: wrote " << (o.out_dir / "sweep.csv").string()
            << (plotted ? ", compute_vs_objects.png, latency_histogram.png" : " (no plots)") << "\n";
  bool all_ok = true;
  for (const Outcome& r : runs) all_ok = all_ok && (r.status == "ok" || r.status.rfind("cut:", 0) == 0);
  return all_ok && plotted ? kExitOk : kExitFailure;
}

int run_moving_sweep(const Options& o) {
  const std::vector<double> fractions = {0.0, 0.01, 0.1, 0.5, 1.0};
  const std::uint32_t n = o.was_given("--objects") ? o.run.scene.objects : 1000;
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir / "logs", ec);
  if (ec) {
    std::cerr << "sg-perf: cannot create " << o.out_dir.string() << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  const Machine machine = this_machine();
  std::cerr << "sg-perf --sweep-moving: N = " << n << ", incremental; " << machine_line(machine) << "\n";
  // One period for every fraction: a longer sleep between cycles leaves the
  // caches colder and the cycle slower, which would blur the comparison.
  const std::uint32_t period_us = o.was_given("--period-us") ? o.run.period_us : 5000;
  std::vector<Outcome> runs;
  for (const double f : fractions) {
    Plan plan;
    plan.mode = EvaluationMode::kIncremental;
    plan.objects = n;
    plan.moving = f;
    size_plan(plan, o, 1e-3, 1e-3);
    plan.period_us = period_us;
    plan.cycles = static_cast<std::uint32_t>(
        std::clamp(o.sweep_budget_s / (period_us * 1e-6), 20.0, static_cast<double>(o.run.cycles)));
    plan.timeout_s = 120 + 4 * (plan.cycles + plan.warmup) * period_us * 1e-6;
    Outcome run = run_child(plan, o.run, o.out_dir / "logs");
    runs.push_back(run);
    progress(runs.size(), fractions.size(), run);
  }
  write_csv(runs, o.out_dir / "sweep_moving.csv");
  write_dat(runs, EvaluationMode::kIncremental, true, o.out_dir / "sweep_moving.dat");
  const std::string script =
      "set terminal pngcairo size 1000,600 font ',10'\n"
      "set output 'compute_vs_moving.png'\n"
      "set title \"incremental step() compute time against the moving fraction, N = " + std::to_string(n) +
      "\\n" + machine_line(machine) + "\" noenhanced\n"
      "set xlabel 'objects moved per cycle (% of N)'\n"
      "set ylabel 'compute time per cycle (us)'\n"
      "set y2label 'objects changed per cycle (engine count, grippers included)'\n"
      "set ytics nomirror\n"
      "set y2tics\n"
      "set grid\n"
      "set key top left\n"
      "plot 'sweep_moving.dat' using 1:2 with linespoints lw 2 pt 7 title 'compute p50', \\\n"
      "     'sweep_moving.dat' using 1:3 with linespoints lw 2 pt 5 dt 2 title 'compute p99', \\\n"
      "     'sweep_moving.dat' using 1:4 axes x1y2 with points pt 2 ps 1.5 lc rgb '#555555' title 'changed objects'\n";
  const bool plotted = plot(o.out_dir, "compute_vs_moving.gp", script);
  std::printf("%8s  %12s %12s %12s  %12s\n", "moving %", "p50 us", "p99 us", "max us", "changed/cyc");
  for (const Outcome& r : runs) {
    std::printf("%8.1f  %12.1f %12.1f %12.1f  %12.1f\n", r.plan.moving * 100, figure(r, "compute_us", "p50"),
                figure(r, "compute_us", "p99"), figure(r, "compute_us", "max"),
                figure(r, "per_cycle", "changed_objects"));
  }
  bool all_ok = plotted;
  for (const Outcome& r : runs) all_ok = all_ok && r.status == "ok";
  return all_ok ? kExitOk : kExitFailure;
}

}  // namespace sg::perf
