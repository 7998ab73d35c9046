# sg on the wire as ROS 2 sees it, with no ROS 2 installed: an endpoint made
# the way rmw_cyclonedds makes its own, against sgd; sgd's serialised samples
# decoded, and poses encoded, by Foxglove's ROS 2 CDR code under Node
# (tests/ros2/node: `npm ci`, which scripts/install-deps runs). The tests fail,
# never skip, when node or its packages are missing.
add_executable(sg_ros2_tests
  test_ros2_wire.cpp
  rmw_style_endpoint.cpp
)
target_include_directories(sg_ros2_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/acceptance
                           ${PROJECT_SOURCE_DIR}/tests/integration ${PROJECT_SOURCE_DIR}/tests/support)
# sg_msgs: the types idlc generated from the .msg files; sg_io: the pose log.
# Not sg_dds: the endpoint is checked against sg's DDS layer, not built on it.
target_link_libraries(sg_ros2_tests PRIVATE sg_msgs sg_io sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_ros2_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(sg_ros2_tests sgd sg sg-sim sg_plugins)
gtest_discover_tests(sg_ros2_tests PROPERTIES TIMEOUT 120 LABELS ros2)  # one label: a list would not pass through
