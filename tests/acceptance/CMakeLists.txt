# docs/SEMANTICS.md "Acceptance" and own scenes, end to end: sg-sim -> pose log -> sg eval; and the
# service over DDS: sg-sim --publish -> sgd -> sg echo, in separate processes.
add_executable(sg_acceptance_tests
  test_thesis.cpp
  test_thesis_actions.cpp
  test_own_scenes.cpp
  test_noise.cpp
  test_service.cpp
  test_conditions_service.cpp
  test_mujoco.cpp
  test_faults.cpp
)
target_include_directories(sg_acceptance_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_acceptance_tests PRIVATE sg_dds sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_acceptance_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(sg_acceptance_tests sg sg-sim sgd sg_plugins)
gtest_discover_tests(sg_acceptance_tests PROPERTIES TIMEOUT 120)
