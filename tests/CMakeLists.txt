include(GoogleTest)
add_subdirectory(plugins)   # fake plugins for the loader tests; sets SG_TEST_PLUGIN_DIR
add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(acceptance)
add_subdirectory(network)     # three hosts in network namespaces (needs root)
add_subdirectory(install)     # cmake --install, the plugin SDK and the example plugin, end to end
if(SG_FUZZ)
  add_subdirectory(fuzz)      # libFuzzer targets (clang): pose log, cell config, sgd's input path
endif()
add_subdirectory(security)    # DDS Security: make-dds-security, permitted and refused participants (docs/SECURITY.md)
add_subdirectory(ros2)        # ROS 2 wire compatibility: an rmw_cyclonedds-style endpoint and Foxglove's CDR (Node) against sgd
add_subdirectory(web)         # sg web in headless Chromium (puppeteer-core): the page, its timeline, conditions, sgd gone and back
add_subdirectory(mcap)        # MCAP recordings: sg record --format mcap, read by sg and by @mcap/core (Node), and the other way
