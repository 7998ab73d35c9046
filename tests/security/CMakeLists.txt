# DDS Security end to end (docs/SECURITY.md). A fixture runs
# scripts/make-dds-security once into the build tree (a CA, the identities sgd,
# source, subscriber and rogue, governance, permissions, a Cyclone config per
# identity); the tests then run sgd, sources and subscribers with and without
# the rights, each with a cell name of its own.
set(SG_SECURITY_FILES ${CMAKE_CURRENT_BINARY_DIR}/dds_security_files)
set(SG_MAKE_DDS_SECURITY ${PROJECT_SOURCE_DIR}/scripts/make-dds-security)

add_executable(sg_security_tests test_dds_security.cpp)
target_include_directories(sg_security_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/tests/integration ${PROJECT_SOURCE_DIR}/tests/acceptance ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_security_tests PRIVATE sg_dds sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(sg_security_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SG_SECURITY_FILES="${SG_SECURITY_FILES}"
  SG_MAKE_DDS_SECURITY="${SG_MAKE_DDS_SECURITY}")
add_dependencies(sg_security_tests sg sg-sim sgd sg_plugins)

add_test(NAME sg_security_make_files
  COMMAND sh -c "rm -rf \"$1\" && \"$0\" \"$1\" --cell security_test" ${SG_MAKE_DDS_SECURITY} ${SG_SECURITY_FILES})
set_tests_properties(sg_security_make_files PROPERTIES FIXTURES_SETUP sg_security_files TIMEOUT 120)
add_test(NAME sg_security_remove_files COMMAND ${CMAKE_COMMAND} -E rm -rf ${SG_SECURITY_FILES})
set_tests_properties(sg_security_remove_files PROPERTIES FIXTURES_CLEANUP sg_security_files)

gtest_discover_tests(sg_security_tests PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED sg_security_files)
