add_executable(sg_unit_tests
  test_triplet_pool.cpp
)
target_link_libraries(sg_unit_tests PRIVATE sg::core sg_io sg_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(sg_unit_tests)
