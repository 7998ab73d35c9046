# Shared by the tools: the pose-log format (docs/SEMANTICS.md "Pose log"),
# graph printing (docs/SEMANTICS.md "Commands") and small command-line helpers.
add_library(sg_io STATIC
  common/cell_input.cpp
  common/cli.cpp
  common/cycle_input.cpp
  common/pose_log.cpp
  common/graph_format.cpp
  common/time_text.cpp
)
target_include_directories(sg_io PUBLIC common)
target_link_libraries(sg_io PUBLIC sg::core PRIVATE sg_warnings nlohmann_json::nlohmann_json)
# The source tree's config/ is a fallback for executables in the build tree only
# (SG_BUILD_BIN_DIR); an installed one finds <bin>/../share/sg (cli.hpp).
target_compile_definitions(sg_io PRIVATE SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           SG_BUILD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")


# The DDS edge: participants, topics, QoS, conversions (not on any cycle thread).
add_library(sg_dds STATIC dds/dds_edge.cpp dds/pose_publisher.cpp)
target_include_directories(sg_dds PUBLIC dds)
target_link_libraries(sg_dds PUBLIC sg_io sg_msgs CycloneDDS::ddsc PRIVATE sg_warnings)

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
add_subdirectory(alloc_probe)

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
