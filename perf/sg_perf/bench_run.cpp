#include "bench_run.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "alloc_probe.hpp"
#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"
#include "synthetic_cell.hpp"

namespace sg::perf {
namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

std::int64_t to_ns(const timespec& t) noexcept { return std::int64_t{t.tv_sec} * kNsPerSecond + t.tv_nsec; }

timespec from_ns(std::int64_t ns) noexcept {
  return timespec{static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
}

std::int64_t now_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return to_ns(t);
}

// The CPU the load thread spins on: the first one allowed that is not the
// cycle thread's.
int other_cpu(int cycle_cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return -1;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set) && c != cycle_cpu) return c;
  }
  return -1;
}

// A busy loop pinned to `cpu` until `stop`: the other core kept hot, as a
// robot controller's other work would.
void spin(std::atomic<bool>& stop, int cpu) {
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
  volatile double sink = 1.0;
  while (!stop.load(std::memory_order_relaxed)) {
    for (int i = 0; i < 10'000; ++i) sink = sink * 1.0000001 + 1e-9;
  }
}

// "subject relation object" lines in the stable order of docs/SEMANTICS.md "Output order".
std::vector<std::string> graph_lines(const CellModel& model, const SceneState& state) {
  std::vector<Triplet> all;
  state.snapshot(all);
  std::vector<std::string> lines;
  lines.reserve(all.size());
  for (const Triplet& t : all) {
    lines.push_back(std::string(state.object_id(t.subject)) + " " + model.relation(t.relation).name + " " +
                    std::string(state.object_id(t.object)));
  }
  return lines;
}

std::string graph_hash(const std::vector<std::string>& lines) {
  std::uint64_t h = 14695981039346656037ULL;  // FNV-1a over "subject relation object\n"
  const auto mix = [&h](std::string_view s) {
    for (const char c : s) {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ULL;
    }
  };
  for (const std::string& line : lines) {
    mix(line);
    mix("\n");
  }
  char text[17];
  (void)std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

struct CycleJob {
  const CellModel& model;
  SceneState& state;
  SyntheticCell& scene;
  const RunOptions& options;
  RunResult& result;
  std::optional<Error> error;

  void accumulate(const StepResult& r) noexcept {
    result.samples += r.stats.samples;
    result.changed_objects += r.stats.changed_objects;
    result.candidate_pairs += r.stats.candidate_pairs;
    result.evaluations += r.stats.evaluations;
    result.plugin_errors += r.stats.plugin_errors;
    result.pool_full += r.stats.pool_full;
    result.change_overflow += r.stats.change_overflow;
    result.rejected += r.stats.rejected_total();
    result.graph_changes += r.changed ? 1 : 0;
    result.moved_objects += scene.moved_last();
    result.carried_objects += scene.carried_last();
  }

  // The cycle thread. Warm-up (free-running), then the real-time set-up on
  // this thread, then the measured cycles.
  void run() noexcept {
    const std::int64_t period_ns = std::int64_t{options.period_us} * 1000;
    std::int64_t k = 0;  // scene cycles so far (the frame's time is k * period, in ns)

    const std::int64_t warm_begin = now_ns();
    for (std::uint32_t i = 0; i < options.warmup; ++i, ++k) {
      const PoseFrame frame = scene.next_frame(k * period_ns);
      const std::int64_t t0 = now_ns();
      step(state, frame);
      if (i == 0) result.first_cycle_us = static_cast<double>(now_ns() - t0) * 1e-3;
    }
    result.warmup_s = static_cast<double>(now_ns() - warm_begin) * 1e-9;

    // Start-up, not real-time: mlockall, SCHED_FIFO, affinity.
    {
      Expected<rt::RealtimeReport> report = rt::apply_realtime(options.realtime);
      if (!report) {
        error = report.error();
        return;
      }
      result.realtime = std::move(report).value();
    }

    // ---- REAL-TIME from here to disarm(): no allocation, no I/O. ----------
    const std::uint32_t cycles = options.cycles;
    std::int64_t* const compute = result.compute_ns.data();
    std::int64_t* const wakeup = result.wakeup_ns.data();
    PoseFrame frame = scene.next_frame(k++ * period_ns);
    const std::uint64_t faults_before = probe::minor_faults();
    probe::arm();
    const std::uint64_t allocations_before = probe::allocations();
    std::uint64_t in_step = 0;
    const std::int64_t measure_begin = now_ns();
    std::int64_t next = measure_begin + period_ns;
    for (std::uint32_t i = 0; i < cycles; ++i) {
      const timespec deadline = from_ns(next);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) != 0) {
      }
      timespec woke{}, begin{}, end{};
      clock_gettime(CLOCK_MONOTONIC, &woke);
      const std::uint64_t a0 = probe::allocations();
      clock_gettime(CLOCK_MONOTONIC, &begin);
      const StepResult r = step(state, frame);
      clock_gettime(CLOCK_MONOTONIC, &end);
      in_step += probe::allocations() - a0;
      wakeup[i] = to_ns(woke) - next;
      compute[i] = to_ns(end) - to_ns(begin);
      accumulate(r);
      // The next frame, before the next deadline (outside compute time).
      if (i + 1 < cycles) frame = scene.next_frame(k++ * period_ns);
      next += period_ns;
      const std::int64_t late = now_ns() - next;
      if (late > 0) {  // missed periods are counted and skipped, never caught up
        const std::int64_t missed = late / period_ns + 1;
        result.overruns += static_cast<std::uint64_t>(missed);
        next += missed * period_ns;
      }
    }
    result.measured_s = static_cast<double>(now_ns() - measure_begin) * 1e-9;
    result.allocations = probe::allocations() - allocations_before;
    probe::disarm();
    result.minor_faults = probe::minor_faults() - faults_before;
    result.allocations_in_step = in_step;
    // ---- end of the real-time part ----------------------------------------
  }
};

}  // namespace

Expected<RunResult> run_benchmark(const RunOptions& options) {
  Expected<std::string> text = synthetic_cell_config(options.scene);
  if (!text) return text.error();
  Expected<CellConfig> config = parse_cell_config(*text, "sg-perf-synthetic-cell.toml");
  if (!config) return config.error();
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return Error{"sg-perf: cannot find its own executable (/proc/self/exe): " + ec.message()};
  const std::filesystem::path dirs[] = {default_plugin_dir_for(exe)};
  Expected<CellModel> built = CellModel::build(*config, dirs);
  if (!built) return built.error();
  const CellModel& model = *built;
  const std::optional<TypeId> cube = model.find_type("cube");
  const std::optional<TypeId> cone = model.find_type("cone");
  if (!cube || !cone) return Error{"sg-perf: the thesis cell has no cube or no cone type"};

  RunResult result;
  result.options = options;
  auto state = std::make_unique<SceneState>(model);
  state->set_mode(options.mode);
  SyntheticCell scene(options.scene, model.type(*cube).dims[2], model.type(*cone).dims[1]);
  result.grippers = scene.gripper_count();
  result.towers = scene.tower_count();
  result.cells = scene.cell_count();
  result.compute_ns.assign(options.cycles, 0);
  result.wakeup_ns.assign(options.cycles, 0);

  // The probe must see a deliberate allocation, or its zeros are worthless.
  result.canary_ok = probe::canary();

  std::atomic<bool> stop_load{false};
  std::thread load;
  if (options.load) {
    result.load_cpu = other_cpu(options.realtime.cpu);
    load = std::thread(spin, std::ref(stop_load), result.load_cpu);
  }
  CycleJob job{model, *state, scene, options, result, std::nullopt};
  std::thread cycle([&job] { job.run(); });
  cycle.join();
  stop_load.store(true);
  if (load.joinable()) load.join();
  if (job.error) return *job.error;

  result.placements = scene.placements();
  result.triplets = state->triplets().size();
  result.triplet_capacity = state->triplets().capacity();
  std::vector<std::string> lines = graph_lines(model, *state);
  result.graph_hash = graph_hash(lines);
  if (options.print_graph) result.graph = std::move(lines);
  return result;
}

}  // namespace sg::perf
