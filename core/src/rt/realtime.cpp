#include "sg/rt/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string_view>
#include <system_error>

namespace sg::rt {

namespace {
// A sanitizer's runtime reserves terabytes of shadow memory: mlockall would
// try to fault it all in. Under one, memory is never locked (and the report
// says why).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr const char* kSanitizer = "a sanitizer";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
constexpr const char* kSanitizer = "a sanitizer";
#else
constexpr const char* kSanitizer = nullptr;
#endif
#else
constexpr const char* kSanitizer = nullptr;
#endif
}  // namespace

std::string RealtimeReport::summary() const {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (mlocked) add("memory locked");
  if (sched_fifo) add("SCHED_FIFO " + std::to_string(priority));
  if (cpu >= 0) add("cpu " + std::to_string(cpu));
  if (s.empty()) s = "default scheduling";
  for (const std::string& f : failures) s += "; " + f;
  return s;
}

namespace {

// CAP_IPC_LOCK (bit 14) in the effective set, from /proc/self/status: root in
// a container may lack it, so the uid says nothing.
bool has_ipc_lock() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return false;
  char line[256];
  unsigned long long caps = 0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, "CapEff:", 7) == 0) {
      caps = std::strtoull(line + 7, nullptr, 16);
      break;
    }
  }
  (void)std::fclose(f);  // read only: nothing to lose
  return (caps >> 14) & 1u;
}

}  // namespace

std::optional<Policy> parse_policy(std::string_view text) {
  if (text == "off") return Policy::kOff;
  if (text == "try") return Policy::kTry;
  if (text == "require") return Policy::kRequire;
  return std::nullopt;
}

Expected<RealtimeReport> apply_realtime(const RealtimeRequest& request) {
  RealtimeReport report;
  if (request.policy == Policy::kOff) return report;

  if (request.lock_memory && kSanitizer != nullptr) {
    report.failures.push_back(std::string("memory not locked: built with ") + kSanitizer +
                              " (its shadow memory cannot be locked)");
  } else if (request.lock_memory) {
    // With a finite RLIMIT_MEMLOCK and no CAP_IPC_LOCK, MCL_FUTURE would make
    // every later allocation past the limit fail (in DDS, in the tools):
    // lock what is mapped now only, and say so.
    rlimit limit{};
    getrlimit(RLIMIT_MEMLOCK, &limit);
    int flags = MCL_CURRENT | MCL_FUTURE;
    if (limit.rlim_cur != RLIM_INFINITY && !has_ipc_lock()) {
      flags = MCL_CURRENT;
      report.failures.push_back("MCL_FUTURE not used: RLIMIT_MEMLOCK is " + std::to_string(limit.rlim_cur / 1024) +
                                " KiB and the process lacks CAP_IPC_LOCK (later allocations would fail)");
    }
    if (mlockall(flags) == 0) {
      report.mlocked = true;
    } else {
      report.failures.push_back(
          std::string("mlockall failed: ") + std::generic_category().message(errno) +
          (errno == ENOMEM || errno == EPERM ? " (raise RLIMIT_MEMLOCK or grant CAP_IPC_LOCK)" : ""));
    }
  }

  sched_param param{};
  param.sched_priority = request.priority;
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); rc == 0) {
    report.sched_fifo = true;
    report.priority = request.priority;
  } else {
    report.failures.push_back("SCHED_FIFO " + std::to_string(request.priority) +
                              " refused: " + std::generic_category().message(rc) +
                              (rc == EPERM ? " (grant CAP_SYS_NICE or an rtprio limit)" : ""));
  }

  if (request.cpu >= 0) {
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    if (request.cpu >= cpus) {
      report.failures.push_back("cpu " + std::to_string(request.cpu) + " does not exist (" + std::to_string(cpus) +
                                " online)");
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(request.cpu, &set);
      if (const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set); rc == 0) {
        report.cpu = request.cpu;
      } else {
        report.failures.push_back("pinning to cpu " + std::to_string(request.cpu) +
                                  " failed: " + std::generic_category().message(rc));
      }
    }
  }

  // An MCL_CURRENT-only lock is a note, not a failure of `require`.
  std::size_t hard_failures = 0;
  for (const std::string& f : report.failures) hard_failures += f.rfind("MCL_FUTURE not used", 0) != 0;
  if (request.policy == Policy::kRequire && hard_failures > 0) {
    return Error{"real-time set-up required but incomplete: " + report.summary()};
  }
  return report;
}

}  // namespace sg::rt
