# docs/SEMANTICS.md "Acceptance" and own scenes, end to end: sg-sim -> pose log -> sg eval; and the
# service over DDS: sg-sim --publish -> sgd -> sg echo, in separate processes.
add_executable(sg_acceptance_tests
  test_thesis.cpp
  test_thesis_actions.cpp
  test_segment.cpp
  test_learn.cpp
  test_task.cpp
  test_own_scenes.cpp
  test_noise.cpp
  test_mujoco.cpp
  test_faults.cpp
  test_client.cpp
)
target_include_directories(sg_acceptance_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_acceptance_tests PRIVATE sg_client_static sgd_service sg_dds sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json
                      Eigen3::Eigen)
target_compile_definitions(sg_acceptance_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SG_PLUGIN_DIR_FOR_TESTS="${SG_PLUGIN_OUTPUT_DIR}"
  SG_TEST_PLUGIN_DIR="${SG_TEST_PLUGIN_DIR}"
  SG_EXAMPLE_STACK="$<TARGET_FILE:sg_example_stack>")
add_dependencies(sg_acceptance_tests sg sg-sim sgd sg_plugins sg_test_plugins sg_example_stack)
gtest_discover_tests(sg_acceptance_tests PROPERTIES TIMEOUT 120)

# The service end to end (sg-sim --publish -> sgd -> sg echo) and its
# condition service, in an executable of their own: the ThreadSanitizer
# build (CMakePresets.json "tsan") runs these against sgd, and builds this,
# not the whole acceptance suite.
add_executable(sg_service_tests test_service.cpp test_conditions_service.cpp)
target_include_directories(sg_service_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_service_tests PRIVATE sgd_service sg_dds sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json
                      Eigen3::Eigen)
target_compile_definitions(sg_service_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SG_PLUGIN_DIR_FOR_TESTS="${SG_PLUGIN_OUTPUT_DIR}")
add_dependencies(sg_service_tests sg sg-sim sgd sg_plugins)
gtest_discover_tests(sg_service_tests PROPERTIES TIMEOUT 120)

# import sg (docs/CLIENT.md "Python"): the module and examples/client/stack.py
# against sgd, as the C++ client's tests above.
if(TARGET sg_python)
  add_test(NAME client_python COMMAND ${SG_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_client.py)
  set_tests_properties(client_python PROPERTIES TIMEOUT 120 LABELS "dds" ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SG_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};SG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# Generated demonstrations (tests/demonstration/eval, docs/DEMONSTRATION.md
# "Evaluated on generated demonstrations"): 3 random pick-and-place scenes of
# 5-8 objects, kinematic, at noise 0 and 1 mm / 0.5 deg; fails (exit 3) when
# boundary F1 or effect recall at noise 0 is below 1. tomllib: Python 3.11.
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter)
add_test(NAME demonstration_eval_quick
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/demonstration/eval/evaluate.py --quick
          --bin-dir ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(demonstration_eval_quick PROPERTIES TIMEOUT 120)
