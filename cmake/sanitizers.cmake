# Sanitizers and fuzzing for the whole build (CMakePresets.json: asan, tsan). Every target, plugins included, is instrumented alike, so a plugin's
# error shows up in the host that loads it.
#   SG_SANITIZE  e.g. "address;undefined" or "thread"; any error aborts
#                (-fno-sanitize-recover), so a test that meets one fails.
#   SG_FUZZ      the libFuzzer targets in tests/fuzz (clang only); the code
#                under test gets coverage instrumentation (fuzzer-no-link).
set(SG_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address;undefined or thread")
option(SG_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)

# SG_ALLOC_PROBE: whether the allocation probe (tools/alloc_probe) can be
# linked. It replaces malloc and operator new, which a sanitizer's runtime
# owns; so under a sanitizer the executables that need it — the zero-
# allocation proof (sg_alloc_tests) and sg-perf with its smoke test — are
# not built. They run in the plain build.
set(SG_ALLOC_PROBE ON)
if(SG_SANITIZE)
  list(JOIN SG_SANITIZE "," sg_sanitizers)
  add_compile_options(-fsanitize=${sg_sanitizers} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${sg_sanitizers})
  # Tests whose worth is in their count (the random property tests) run a
  # sample of it under a sanitizer, which finds memory errors in the first
  # hundred cases as well as in the thousandth, at ten times the cost.
  add_compile_definitions(SG_SANITIZED=1)
  set(SG_ALLOC_PROBE OFF)
endif()

if(SG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SG_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++ "
                        "or the 'fuzz' preset; this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
