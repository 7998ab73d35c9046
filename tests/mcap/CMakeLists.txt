# MCAP recordings (docs/MCAP.md) end to end: sg record --format mcap on a
# live cell, read by sg eval and sg replay and by Foxglove's @mcap/core and
# ROS 2 CDR reader under Node (tests/mcap/node: `npm ci`, which
# scripts/install-deps runs); a file @mcap/core writes, read by sg; a
# recorder killed mid-scene. The tests fail, never skip, when node or its
# packages are missing. The writer's and reader's unit tests are in
# tests/unit/test_mcap.cpp.
add_executable(sg_mcap_tests test_mcap_tools.cpp)
target_include_directories(sg_mcap_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
target_link_libraries(sg_mcap_tests PRIVATE sg_dds sg_io sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_mcap_tests PRIVATE
  SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(sg_mcap_tests sg sgd sg-sim sg_plugins)
gtest_discover_tests(sg_mcap_tests PROPERTIES TIMEOUT 120 LABELS mcap)
