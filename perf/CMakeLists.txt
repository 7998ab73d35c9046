# Benchmarks: harnesses that print figures, never timed tests.
if(SG_WITH_DDS)
  add_executable(sg-latency latency/sg_latency.cpp)
  target_link_libraries(sg-latency PRIVATE sg_dds sg_io sg_warnings)
  add_executable(sg-check-latency latency/sg_check_latency.cpp)
  target_link_libraries(sg-check-latency PRIVATE sg_dds sg_io sg_warnings)
endif()

if(SG_ALLOC_PROBE)  # not under a sanitizer (cmake/sanitizers.cmake)
# sg-perf: the engine's step() on a pinned thread over synthetic cells of N
# objects, incremental against naive (issue 4). The thesis cell's text is
# embedded at configure time, so the benchmark's cells follow config/ and the
# executable needs no source tree at run time.
set(SG_PERF_THESIS_CELL ${PROJECT_SOURCE_DIR}/config/thesis_cell.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SG_PERF_THESIS_CELL})
file(READ ${SG_PERF_THESIS_CELL} SG_PERF_THESIS_CELL_TEXT)
configure_file(sg_perf/thesis_cell_text.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/thesis_cell_text.hpp @ONLY)

add_executable(sg-perf
  sg_perf/main.cpp
  sg_perf/options.cpp
  sg_perf/synthetic_cell.cpp
  sg_perf/bench_run.cpp
  sg_perf/report.cpp
  sg_perf/sweep.cpp
)
target_include_directories(sg-perf PRIVATE sg_perf ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(sg-perf PRIVATE sg::core sg_io sg_alloc_probe sg_warnings Threads::Threads
                      nlohmann_json::nlohmann_json)
# Figures from an unoptimised build mean little: sg-perf reports its build type.
target_compile_definitions(sg-perf PRIVATE SG_PERF_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
# The plugins are loaded from <bin>/../lib/sg/plugins at run time.
add_dependencies(sg-perf sg_plugins)
# bench-conditions: the condition fast path (ground checks, a three-variable
# query over 100 objects, 100 watches beside step()) on sg-perf's synthetic
# cells (docs/PERFORMANCE.md "Conditions"); here for the embedded thesis cell.
add_executable(bench-conditions bench_conditions/main.cpp sg_perf/synthetic_cell.cpp)
target_include_directories(bench-conditions PRIVATE sg_perf ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bench-conditions PRIVATE sg::conditions sg::core sg_warnings)
target_compile_definitions(bench-conditions PRIVATE SG_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
add_dependencies(bench-conditions sg_plugins)
endif()
