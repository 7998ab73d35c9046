# A cell across hosts: pose source, sgd and subscriber in three network
# namespaces joined by veth links (needs root; skips, saying why, without).
add_executable(sg_network_tests test_three_hosts.cpp)
target_include_directories(sg_network_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/tests/integration ${PROJECT_SOURCE_DIR}/tests/acceptance ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_network_tests PRIVATE sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_network_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(sg_network_tests sg sg-sim sgd sg_plugins)
# Each test runs in a process of its own and names its namespaces after it:
# tests running side by side have networks of their own.
gtest_discover_tests(sg_network_tests PROPERTIES TIMEOUT 120)
