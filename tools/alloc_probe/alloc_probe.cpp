// Interposes the C allocator and operator new/delete for the whole
// executable, and counts the calls made by armed threads. glibc exports its
// own implementations as __libc_*; everything forwards to those.

#include "alloc_probe.hpp"

#include <sys/resource.h>

#include <atomic>
#include <csignal>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

// glibc's own allocator entry points, which the probe forwards to: their
// reserved names are glibc's, not ours.
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}
// NOLINTEND(bugprone-reserved-identifier)

namespace {

std::atomic<std::uint64_t> g_allocations{0};
// initial-exec TLS: reading it never allocates (the executable's own TLS).
__attribute__((tls_model("initial-exec"))) thread_local bool t_armed = false;

// SG_PROBE_TRAP=1 in the environment: stop at the first counted allocation
// (SIGTRAP), to find it with a debugger.
bool g_trap = false;

inline void count() noexcept {
  if (!t_armed) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (g_trap) (void)raise(SIGTRAP);
}

}  // namespace

extern "C" {

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}

}  // extern "C"

// operator new and delete, every variant, through the counted malloc.
namespace {
void* checked(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return checked(malloc(n == 0 ? 1 : n)); }
void* operator new[](std::size_t n) { return checked(malloc(n == 0 ? 1 : n)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new(std::size_t n, std::align_val_t a) {
  return checked(memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return checked(memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }
void operator delete(void* p, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { free(p); }

namespace sg::probe {

void arm() noexcept {
  const char* trap = std::getenv("SG_PROBE_TRAP");
  g_trap = trap != nullptr && trap[0] == '1';
  t_armed = true;
}
void disarm() noexcept { t_armed = false; }
std::uint64_t allocations() noexcept { return g_allocations.load(std::memory_order_relaxed); }

bool canary() noexcept {
  const bool was = t_armed;
  const std::uint64_t before = allocations();
  t_armed = true;
  void* volatile p = malloc(64);
  free(p);
  try {
    int* volatile q = new int(7);
    delete q;
  } catch (const std::bad_alloc&) {
    t_armed = was;
    return false;
  }
  t_armed = was;
  return allocations() - before == 2;
}

std::uint64_t minor_faults() noexcept {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return static_cast<std::uint64_t>(u.ru_minflt);
}

}  // namespace sg::probe
