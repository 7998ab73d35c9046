# sg web's page in a real browser: Debian's headless Chromium driven by
# puppeteer-core under Node (tests/web/node: `npm ci`, which
# scripts/install-deps runs), against sgd and sg web in other processes.
# The screenshots of the scene's states are kept in ${CMAKE_BINARY_DIR}/web-artefacts.
add_executable(sg_web_tests test_web.cpp)
target_include_directories(sg_web_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/acceptance
                           ${PROJECT_SOURCE_DIR}/tests/integration ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(sg_web_tests PRIVATE sg_io sg_warnings GTest::gtest_main nlohmann_json::nlohmann_json PkgConfig::httplib)
target_compile_definitions(sg_web_tests PRIVATE
  SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SG_WEB_ARTEFACTS="${CMAKE_BINARY_DIR}/web-artefacts")
add_dependencies(sg_web_tests sgd sg sg-sim sg_plugins)
gtest_discover_tests(sg_web_tests PROPERTIES TIMEOUT 120 LABELS web)
