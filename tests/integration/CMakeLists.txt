# Tests that run the project's executables as a user does.
add_executable(sg_integration_tests
  test_sg_eval.cpp
  test_sg_check.cpp
)
target_include_directories(sg_integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_integration_tests PRIVATE sg_io sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_integration_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SG_TEST_PLUGIN_DIR="${SG_TEST_PLUGIN_DIR}")
add_dependencies(sg_integration_tests sg sg_plugins sg_test_plugins)
gtest_discover_tests(sg_integration_tests)

# The DDS tools (sg-sim --publish, sg record, sg replay, sg dot) in separate
# processes over Cyclone DDS on config/dds/loopback.xml.
add_executable(sg_dds_tool_tests
  test_dds_tools.cpp
)
target_include_directories(sg_dds_tool_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sg_dds_tool_tests PRIVATE sg_dds sg_io sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_dds_tool_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(sg_dds_tool_tests sg sg-sim sgd sg-latency sg_plugins)
gtest_discover_tests(sg_dds_tool_tests PROPERTIES TIMEOUT 120)

# sg-perf, the benchmark harness, as a smoke test: every field, zero
# allocations, both modes agree on the graph. Never asserts a time.
if(SG_ALLOC_PROBE)  # sg-perf is not built under a sanitizer
add_executable(sg_perf_tests
  test_sg_perf.cpp
)
target_include_directories(sg_perf_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sg_perf_tests PRIVATE sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_perf_tests PRIVATE SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(sg_perf_tests sg-perf)
gtest_discover_tests(sg_perf_tests PROPERTIES TIMEOUT 300)
endif()

# sg-bridge-tcp against a pose server in the test, into sgd / sg record over
# DDS on config/dds/loopback.xml; the PyRep server script compiles.
add_executable(sg_bridge_tcp_tests test_bridge_tcp.cpp)
target_include_directories(sg_bridge_tcp_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/acceptance
                           ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_bridge_tcp_tests PRIVATE sg_io sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json
                      Eigen3::Eigen)
target_compile_definitions(sg_bridge_tcp_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(sg_bridge_tcp_tests sg-bridge-tcp sg sgd sg-sim sg_plugins)
gtest_discover_tests(sg_bridge_tcp_tests PROPERTIES TIMEOUT 180)

# sg plugin-check on the built-in plugins (all pass) and on every fake bad
# plugin of tests/plugins (each fails with its own reason).
if(SG_ALLOC_PROBE)  # sg-plugin-check is not built under a sanitizer
add_executable(sg_plugin_check_tests test_plugin_check.cpp)
target_include_directories(sg_plugin_check_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sg_plugin_check_tests PRIVATE sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_plugin_check_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SG_PLUGIN_DIR="${SG_PLUGIN_OUTPUT_DIR}"
  SG_TEST_PLUGIN_DIR="${SG_TEST_PLUGIN_DIR}")
add_dependencies(sg_plugin_check_tests sg sg-plugin-check sg_plugins sg_test_plugins)
gtest_discover_tests(sg_plugin_check_tests PROPERTIES TIMEOUT 120)
endif()
