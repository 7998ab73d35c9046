#include "report.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

namespace sg::perf {
namespace {

// Rounded to 1/per_unit (a division, so that the result prints short).
double round_to(double v, double per_unit) { return std::round(v * per_unit) / per_unit; }

nlohmann::ordered_json to_json(const Distribution& d) {
  return {{"p50", round_to(d.p50, 100)},   {"p99", round_to(d.p99, 100)},
          {"p999", round_to(d.p999, 100)}, {"max", round_to(d.max, 100)},
          {"min", round_to(d.min, 100)},   {"mean", round_to(d.mean, 100)}};
}

double per_cycle(std::uint64_t sum, const RunResult& r) {
  return r.options.cycles == 0 ? 0.0 : round_to(static_cast<double>(sum) / r.options.cycles, 100);
}

}  // namespace

Distribution distribution_us(std::span<const std::int64_t> ns) {
  Distribution d;
  if (ns.empty()) return d;
  std::vector<std::int64_t> sorted(ns.begin(), ns.end());
  std::sort(sorted.begin(), sorted.end());
  const auto rank = [&sorted](double p) {  // nearest rank
    const auto n = static_cast<double>(sorted.size());
    const auto i = static_cast<std::size_t>(std::max(1.0, std::ceil(p * n))) - 1;
    return static_cast<double>(sorted[std::min(i, sorted.size() - 1)]) * 1e-3;
  };
  d.p50 = rank(0.50);
  d.p99 = rank(0.99);
  d.p999 = rank(0.999);
  d.max = static_cast<double>(sorted.back()) * 1e-3;
  d.min = static_cast<double>(sorted.front()) * 1e-3;
  double sum = 0;
  for (const std::int64_t v : sorted) sum += static_cast<double>(v);
  d.mean = sum / static_cast<double>(sorted.size()) * 1e-3;
  return d;
}

BuildInfo this_build() noexcept {
#ifdef __OPTIMIZE__
  constexpr bool optimized = true;
#else
  constexpr bool optimized = false;
#endif
#ifdef SG_PERF_BUILD_TYPE
  const char* type = SG_PERF_BUILD_TYPE[0] != '\0' ? SG_PERF_BUILD_TYPE : "(none)";
#else
  const char* type = "(unknown)";
#endif
  return BuildInfo{type, optimized};
}

Machine this_machine() {
  Machine m;
  utsname u{};
  if (uname(&u) == 0) m.kernel = u.release;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) m.cpu_model = line.substr(line.find_first_not_of(" \t", colon + 1));
      break;
    }
  }
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  m.cpus = n > 0 ? static_cast<unsigned>(n) : 0;
  return m;
}

nlohmann::ordered_json to_json(const RunResult& r, const Machine& m) {
  const RunOptions& o = r.options;
  nlohmann::ordered_json j;
  j["mode"] = to_string(o.mode);
  j["objects"] = o.scene.objects;
  j["grippers"] = r.grippers;
  j["moving_fraction"] = o.scene.moving_fraction;
  j["cycles"] = o.cycles;
  j["warmup_cycles"] = o.warmup;
  j["period_us"] = o.period_us;
  j["rt"] = {{"policy", to_string(o.realtime.policy)},
             {"sched_fifo", r.realtime.sched_fifo},
             {"priority", r.realtime.priority},
             {"mlocked", r.realtime.mlocked},
             {"cpu", r.realtime.cpu},
             {"failures", r.realtime.failures}};
  j["load"] = o.load;
  j["load_cpu"] = r.load_cpu;
  j["compute_us"] = to_json(distribution_us(r.compute_ns));
  j["wakeup_us"] = to_json(distribution_us(r.wakeup_ns));
  j["overruns"] = r.overruns;
  // Without a canary that the probe saw, a zero proves nothing: no figure.
  if (r.canary_ok) {
    j["allocations"] = r.allocations;
    j["allocations_in_step"] = r.allocations_in_step;
  } else {
    j["allocations"] = nullptr;
    j["allocations_in_step"] = nullptr;
  }
  j["allocation_probe"] = r.canary_ok ? "canary seen" : "canary NOT seen: allocation counts withheld";
  j["minor_faults"] = r.minor_faults;
  j["triplets"] = r.triplets;
  j["triplet_capacity"] = r.triplet_capacity;
  j["graph_hash"] = r.graph_hash;
  j["per_cycle"] = {{"samples", per_cycle(r.samples, r)},
                    {"moved_objects", per_cycle(r.moved_objects, r)},
                    {"carried_objects", per_cycle(r.carried_objects, r)},
                    {"changed_objects", per_cycle(r.changed_objects, r)},
                    {"candidate_pairs", per_cycle(r.candidate_pairs, r)},
                    {"evaluations", per_cycle(r.evaluations, r)}};
  j["graph_changed_cycles"] = r.graph_changes;
  j["placements"] = r.placements;
  j["errors"] = {{"plugin_errors", r.plugin_errors},
                 {"pool_full", r.pool_full},
                 {"change_overflow", r.change_overflow},
                 {"rejected_samples", r.rejected}};
  j["scene"] = {{"seed", o.scene.seed},
                {"cone_fraction", o.scene.cone_fraction},
                {"towers", r.towers},
                {"grid_cells", r.cells},
                {"spacing_m", o.scene.spacing_m},
                {"nudge_m", o.scene.nudge_m},
                {"noise_pos_m", o.scene.noise_pos_m},
                {"noise_rot_rad", o.scene.noise_rot_rad},
                {"close_to_m", o.scene.close_to_m},
                {"immediate", o.scene.immediate},
                {"frame", o.scene.frame == FrameContent::kFull ? "full" : "delta"}};
  j["first_cycle_us"] = round_to(r.first_cycle_us, 100);
  j["warmup_s"] = round_to(r.warmup_s, 1000);
  j["measured_s"] = round_to(r.measured_s, 1000);
  j["machine"] = {{"kernel", m.kernel}, {"cpu_model", m.cpu_model}, {"cpus", m.cpus}};
  j["build"] = {{"type", this_build().type}, {"optimized", this_build().optimized}};
  return j;
}

std::string to_text(const RunResult& r, const Machine& m) {
  const RunOptions& o = r.options;
  const Distribution c = distribution_us(r.compute_ns);
  const Distribution w = distribution_us(r.wakeup_ns);
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << "sg-perf " << to_string(o.mode) << ": " << o.scene.objects << " objects, " << r.grippers << " grippers, "
    << o.scene.moving_fraction * 100 << " % moving, " << o.cycles << " cycles at " << o.period_us << " us"
    << (o.load ? ", load on cpu " + std::to_string(r.load_cpu) : std::string()) << "\n";
  s << "machine:     " << m.cpus << " cpus, " << m.cpu_model << ", kernel " << m.kernel << "; build "
    << this_build().type << (this_build().optimized ? "" : " (NOT optimised)") << "\n";
  s << "real time:   " << r.realtime.summary() << "\n";
  s << "compute us:  p50 " << c.p50 << "  p99 " << c.p99 << "  p99.9 " << c.p999 << "  max " << c.max << "  mean "
    << c.mean << "\n";
  s << "wake-up us:  p50 " << w.p50 << "  p99 " << w.p99 << "  p99.9 " << w.p999 << "  max " << w.max << "\n";
  s << "overruns:    " << r.overruns << "\n";
  if (r.canary_ok) {
    s << "allocations: " << r.allocations << " (in step(): " << r.allocations_in_step << ")\n";
  } else {
    s << "allocations: unknown (the probe's canary was not seen)\n";
  }
  s << "minor faults: " << r.minor_faults << "\n";
  s << "per cycle:   " << per_cycle(r.changed_objects, r) << " changed objects, " << per_cycle(r.candidate_pairs, r)
    << " candidate pairs, " << per_cycle(r.evaluations, r) << " evaluations\n";
  s << "graph:       " << r.triplets << " triplets (capacity " << r.triplet_capacity << "), hash " << r.graph_hash
    << ", " << r.placements << " placements\n";
  const std::uint64_t errors = r.plugin_errors + r.pool_full + r.change_overflow + r.rejected;
  if (errors > 0) {
    s << "ERRORS:      plugin " << r.plugin_errors << ", pool full " << r.pool_full << ", change overflow "
      << r.change_overflow << ", rejected samples " << r.rejected << "\n";
  }
  return s.str();
}

bool write_samples(const RunResult& r, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) return false;
  out << "# compute_us\twakeup_us\n";
  out.setf(std::ios::fixed);
  out.precision(3);
  for (std::size_t i = 0; i < r.compute_ns.size(); ++i) {
    out << static_cast<double>(r.compute_ns[i]) * 1e-3 << '\t' << static_cast<double>(r.wakeup_ns[i]) * 1e-3 << '\n';
  }
  return static_cast<bool>(out);
}

}  // namespace sg::perf
