# sg: eval (offline) and the live tools over DDS.
add_executable(sg
  sg/main.cpp
  sg/eval.cpp
  sg/echo.cpp
  sg/dot.cpp
  sg/record.cpp
  sg/replay.cpp
  sg/status.cpp
  sg/plugin_check_exec.cpp
)
target_link_libraries(sg PRIVATE sg_dds sg_io sg::core sg_warnings nlohmann_json::nlohmann_json)

# sgd: the service. The cycle thread (cycle_loop) and the I/O thread (main).
add_executable(sgd sgd/main.cpp sgd/cycle_loop.cpp)
target_link_libraries(sgd PRIVATE sg_dds sg_io sg::core sg_warnings Threads::Threads)

# sg-plugin-check (`sg plugin-check` execs it from its own directory): the
# plugin conformance check. Its own executable because it links the
# allocation probe, which replaces the allocator of the whole executable.
# Not under a sanitizer (cmake/sanitizers.cmake): there `sg plugin-check`
# says it is unavailable.
if(SG_ALLOC_PROBE)
  add_executable(sg-plugin-check sg/plugin_check.cpp)
  target_link_libraries(sg-plugin-check PRIVATE sg_alloc_probe sg_io sg::core sg_warnings nlohmann_json::nlohmann_json)
  add_dependencies(sg sg-plugin-check)
endif()
