// One sg-perf run: a synthetic cell, the engine's step() on a cycle thread
// at a period with absolute deadlines, measured after a warm-up. Not
// real-time code itself: it sets up, starts and joins the cycle thread, whose
// body (bench_run.cpp, marked) is.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "options.hpp"
#include "sg/expected.hpp"
#include "sg/rt/realtime.hpp"

namespace sg::perf {

struct RunResult {
  RunOptions options;
  std::uint32_t grippers = 0;
  std::uint32_t towers = 0;
  std::uint32_t cells = 0;
  rt::RealtimeReport realtime;
  int load_cpu = -1;                      // -1: no load thread
  std::vector<std::int64_t> compute_ns;   // step() alone, per measured cycle
  std::vector<std::int64_t> wakeup_ns;    // wake-up minus deadline, per measured cycle
  std::uint64_t overruns = 0;             // periods missed (skipped, never caught up)
  bool canary_ok = false;                 // false: the allocation counts mean nothing
  std::uint64_t allocations = 0;          // armed over the measured cycles, cycle thread
  std::uint64_t allocations_in_step = 0;  // of which inside step()
  std::uint64_t minor_faults = 0;         // cycle thread, measured cycles
  // Sums over the measured cycles (from StepStats and the scene).
  std::uint64_t samples = 0, changed_objects = 0, candidate_pairs = 0, evaluations = 0;
  std::uint64_t moved_objects = 0, carried_objects = 0;
  std::uint64_t plugin_errors = 0, pool_full = 0, change_overflow = 0, rejected = 0;
  std::uint64_t graph_changes = 0;        // cycles in which the graph changed
  std::uint64_t placements = 0;           // pick-and-place operations finished, whole run
  std::uint32_t triplets = 0;             // pool size at the end
  std::uint32_t triplet_capacity = 0;
  std::string graph_hash;                 // FNV-1a of the final graph as text, in the stable order
  std::vector<std::string> graph;         // the final graph, with --print-graph
  double first_cycle_us = 0;              // the step() that met every object
  double warmup_s = 0;
  double measured_s = 0;
};

// Builds the cell, runs, measures. An error: the cell did not build, or the
// real-time set-up was refused under --rt require.
Expected<RunResult> run_benchmark(const RunOptions& options);

}  // namespace sg::perf
