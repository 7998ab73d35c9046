add_executable(sg_unit_tests
  test_segment.cpp
  test_learn.cpp
  test_task.cpp
  test_triplet_pool.cpp
  test_realtime.cpp
  test_sdk_geometry.cpp
  test_geometry.cpp
  test_support_property.cpp
  test_support_scenes.cpp
  test_engine.cpp
  test_sample_check.cpp
  test_objects_leave.cpp
  test_dwell.cpp
  test_pose_filter.cpp
  test_pose_log.cpp
  test_mcap.cpp
  test_time_text.cpp
  test_text.cpp
  test_conditions.cpp
  test_conditions_fast.cpp
  test_cli.cpp
  test_cell_config.cpp
  test_toml_reader.cpp
  test_plugins.cpp
  test_explain.cpp
  test_plugin_loader.cpp
  test_sim.cpp
  test_mujoco_model.cpp
)
target_include_directories(sg_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(sg_unit_tests PRIVATE sg_sim sg::conditions sg::demonstration sg::core sg_io sg_warnings GTest::gtest_main Eigen3::Eigen fcl Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(sg_unit_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_PLUGIN_DIR_FOR_TESTS="${SG_PLUGIN_OUTPUT_DIR}"
  SG_TEST_PLUGIN_DIR="${SG_TEST_PLUGIN_DIR}")
add_dependencies(sg_unit_tests sg_plugins sg_test_plugins)
gtest_discover_tests(sg_unit_tests)

# The lock-free hand-overs between sgd's threads (the pose mailbox, the
# change ring), in an executable of their own: the ThreadSanitizer build
# (CMakePresets.json "tsan") builds this, not the whole unit suite.
add_executable(sg_rt_unit_tests test_pose_mailbox.cpp)
target_include_directories(sg_rt_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(sg_rt_unit_tests PRIVATE sg::core sg_warnings GTest::gtest_main Threads::Threads)
gtest_discover_tests(sg_rt_unit_tests)

# The allocation-free proof runs in its own executable: the probe replaces the
# allocator of the executable it is linked into (so not under a sanitizer).
if(SG_ALLOC_PROBE)
add_executable(sg_alloc_tests test_allocation_free.cpp test_conditions_allocation_free.cpp)
target_include_directories(sg_alloc_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_alloc_tests PRIVATE sg_alloc_probe sg_sim sg_io sg::conditions sg::core sg_warnings GTest::gtest_main
                      Eigen3::Eigen Threads::Threads)
target_compile_definitions(sg_alloc_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_PLUGIN_DIR_FOR_TESTS="${SG_PLUGIN_OUTPUT_DIR}")
add_dependencies(sg_alloc_tests sg_plugins)
gtest_discover_tests(sg_alloc_tests PROPERTIES TIMEOUT 300)
endif()

# sg-bridge-tcp's socket-free half: Euler conventions, map, de-framer, parser.
add_executable(sg_bridge_unit_tests test_bridge_frame.cpp)
target_link_libraries(sg_bridge_unit_tests PRIVATE sg_bridge sg_sim sg::core sg_warnings GTest::gtest_main Eigen3::Eigen)
target_compile_definitions(sg_bridge_unit_tests PRIVATE SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
gtest_discover_tests(sg_bridge_unit_tests)

# <sg/plugin.h> as a C plugin sees it: strict C11, the documented layout.
add_executable(sg_plugin_h_c11 plugin_h_c11.c)
target_link_libraries(sg_plugin_h_c11 PRIVATE sg::plugin_api)
set_target_properties(sg_plugin_h_c11 PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(sg_plugin_h_c11 PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${SG_WERROR}>:-Werror>)
add_test(NAME PluginHeader.CompilesAsC11WithTheDocumentedLayout COMMAND sg_plugin_h_c11)

# sgd's parts that make no DDS call: the pose intake and the graph-stream
# protocol, driven directly (no processes, no network).
add_executable(sg_service_unit_tests test_pose_intake.cpp test_graph_stream.cpp test_condition_service.cpp)
target_include_directories(sg_service_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_service_unit_tests PRIVATE sgd_service sg_dds sg_io sg::core sg_warnings GTest::gtest_main
                      Eigen3::Eigen ${CMAKE_DL_LIBS})
target_compile_definitions(sg_service_unit_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_PLUGIN_DIR_FOR_TESTS="${SG_PLUGIN_OUTPUT_DIR}")
add_dependencies(sg_service_unit_tests sg_plugins)
gtest_discover_tests(sg_service_unit_tests)
