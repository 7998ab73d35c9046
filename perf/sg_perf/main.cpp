// sg-perf: the benchmark harness of issue 4 (docs/PERFORMANCE.md). A harness
// that prints figures, never a timed test. Not real-time code, except the
// cycle thread's body in bench_run.cpp.

#include <cstdio>
#include <iostream>
#include <variant>

#include "bench_run.hpp"
#include "sg/io/cli.hpp"
#include "options.hpp"
#include "report.hpp"
#include "sweep.hpp"

namespace {

using namespace sg::perf;

// One run: its figures on stdout, what went wrong around it on stderr.
int run_one(const Options& options) {
  sg::Expected<RunResult> result = run_benchmark(options.run);
  if (!result) {
    std::cerr << "sg-perf: " << result.error().message << "\n";
    return kExitFailure;
  }
  const RunResult& r = *result;
  if (!r.realtime.failures.empty()) {
    std::cerr << "sg-perf: real-time set-up incomplete (--rt " << to_string(options.run.realtime.policy)
              << "): " << r.realtime.summary() << "\n";
  }
  if (!r.canary_ok) std::cerr << "sg-perf: the allocation probe did not see its canary; no allocation figures\n";
  if (options.run.samples_file && !write_samples(r, *options.run.samples_file)) {
    std::cerr << "sg-perf: cannot write " << options.run.samples_file->string() << "\n";
    return kExitFailure;
  }
  for (const std::string& line : r.graph) std::cerr << line << "\n";
  const Machine machine = this_machine();
  if (options.run.format == OutputFormat::kJson) {
    std::cout << to_json(r, machine).dump() << "\n";
  } else {
    std::cout << to_text(r, machine);
  }
  return kExitOk;
}

int run(const Options& options) {
  if (!this_build().optimized) {
    std::cerr << "sg-perf: built without optimisation (CMAKE_BUILD_TYPE " << this_build().type
              << "): configure with -DCMAKE_BUILD_TYPE=RelWithDebInfo for figures that mean something\n";
  }
  if (options.sweep == SweepKind::kObjects) return run_object_sweep(options);
  if (options.sweep == SweepKind::kMoving) return run_moving_sweep(options);
  return run_one(options);
}

int run_tool(int argc, char** argv) {
  std::variant<Options, int> parsed = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&parsed)) return *exit;
  return run(std::get<Options>(parsed));
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sg-perf", run_tool, argc, argv); }
