# sg: eval (offline) and the live tools over DDS.
add_executable(sg
  sg/main.cpp
  sg/eval.cpp
  sg/log_run.cpp
  sg/check.cpp
  sg/segment.cpp
  sg/live_actions.cpp
  sg/learn.cpp
  sg/task.cpp
  sg/echo.cpp
  sg/dot.cpp
  sg/graph_dot.cpp
  sg/record.cpp
  sg/replay.cpp
  sg/status.cpp
  sg/status_json.cpp
  sg/watch.cpp
  sg/plugin_check_exec.cpp
  sg/web.cpp
  sg/web_cell.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
)
target_link_libraries(sg PRIVATE sg_client_static sg_dds sg_io sg::conditions sg::demonstration sg::toml_reader sg::core sg_warnings nlohmann_json::nlohmann_json PkgConfig::httplib Threads::Threads)

# sg web's page, served from the executable (cmake/embed_files.cmake).
set(sg_web_assets ${CMAKE_CURRENT_SOURCE_DIR}/sg/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/sg/web/app.js
                  ${CMAKE_CURRENT_SOURCE_DIR}/sg/web/style.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp -DNAMESPACE=sg::tools
          "-DFILES=${sg_web_assets}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${sg_web_assets} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding sg web's page"
  VERBATIM)

# sgd: the service. The cycle thread (cycle_loop), the I/O thread (io_loop)
# and its pose intake.
# The service's parts, a library so that tests drive the intake without DDS.
add_library(sgd_service STATIC sgd/condition_service.cpp sgd/cycle_loop.cpp sgd/io_loop.cpp sgd/pose_intake.cpp)
target_include_directories(sgd_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sgd)
target_link_libraries(sgd_service PUBLIC sg_dds sg_io sg::core sg::conditions Threads::Threads PRIVATE sg_warnings)
add_executable(sgd sgd/main.cpp)
target_link_libraries(sgd PRIVATE sgd_service sg_warnings)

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
