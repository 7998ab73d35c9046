// sg-perf's figures: percentiles, the JSON object of one run, its text form,
// the machine it ran on. Not real-time code.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "bench_run.hpp"

namespace sg::perf {

struct Distribution {
  double p50 = 0, p99 = 0, p999 = 0, max = 0, min = 0, mean = 0;  // microseconds
};

// Nearest-rank percentiles of nanosecond samples, in microseconds.
Distribution distribution_us(std::span<const std::int64_t> ns);

struct Machine {
  std::string kernel;     // uname -r
  std::string cpu_model;  // /proc/cpuinfo "model name"
  unsigned cpus = 0;      // online CPUs
};

// How this executable was built: CMAKE_BUILD_TYPE, and whether the compiler
// optimised (figures of a -O0 build are not the engine's).
struct BuildInfo {
  const char* type;
  bool optimized;
};
BuildInfo this_build() noexcept;
Machine this_machine();

nlohmann::ordered_json to_json(const RunResult& r, const Machine& m);
std::string to_text(const RunResult& r, const Machine& m);

// Each measured cycle: "compute_us<TAB>wakeup_us".
bool write_samples(const RunResult& r, const std::filesystem::path& file);

}  // namespace sg::perf
