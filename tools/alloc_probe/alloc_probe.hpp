// An allocation probe (Drake's LimitMalloc, Apex's memory checker): counts the
// heap allocations made by armed threads. Linking this library replaces
// malloc, calloc, realloc, free, the aligned variants and every operator
// new/delete of the executable; it is for tests and benchmarks only.
#pragma once

#include <cstdint>

namespace sg::probe {

// Start / stop counting the allocations of the calling thread. Cheap, no
// allocation; may be called on a real-time thread.
void arm() noexcept;
void disarm() noexcept;

// Allocations (malloc, calloc, realloc, aligned, operator new, all variants)
// made by armed threads since the process started.
std::uint64_t allocations() noexcept;

// Proves the probe sees allocations: arms, makes a deliberate malloc and a
// deliberate operator new, and checks both were counted. False means every
// zero this probe reports is worthless.
bool canary() noexcept;

// Minor page faults of the calling thread so far (getrusage RUSAGE_THREAD).
std::uint64_t minor_faults() noexcept;

}  // namespace sg::probe
