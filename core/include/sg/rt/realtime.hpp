// Real-time set-up of a cycle thread (docs/ARCHITECTURE.md "Real time"): memory
// locked, SCHED_FIFO at a priority, pinned to a CPU. Each step reports success
// or the exact reason; the policy says what a failure means: `off` does
// nothing, `try` warns and goes on, `require` refuses to start.
// Start-up only (system calls; call it on the thread to set up, after the
// engine's memory is allocated and warmed up).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sg/expected.hpp"

namespace sg::rt {

enum class Policy { kOff, kTry, kRequire };

struct RealtimeRequest {
  Policy policy = Policy::kOff;
  int priority = 80;   // SCHED_FIFO priority, 1..99
  int cpu = -1;        // pin to this CPU; -1: leave the affinity alone
  bool lock_memory = true;
};

struct RealtimeReport {
  bool mlocked = false;
  bool sched_fifo = false;
  int priority = 0;
  int cpu = -1;                        // the CPU pinned to, -1 if none
  std::vector<std::string> failures;   // one sentence per step that failed
  // "mlockall ok, SCHED_FIFO 80, cpu 1" or "off"; with the failures.
  [[nodiscard]] std::string summary() const;
};

// Applies `request` to the calling thread (and mlockall to the process).
// With Policy::kRequire any failure is an error (the report's failures in the
// message); otherwise the report says what was obtained.
Expected<RealtimeReport> apply_realtime(const RealtimeRequest& request);

// Parses "off", "try", "require".
std::optional<Policy> parse_policy(std::string_view text);

}  // namespace sg::rt
