# Under a sanitizer (cmake/sanitizers.cmake) the install is not tested: that
# build leaves out sg-perf and its executables need the sanitizer's runtime;
# the plain build (scripts/test) runs this test.
if(SG_SANITIZE)
  return()
endif()

# The install and the plugin SDK, end to end (docs/DEPLOYMENT.md, docs/PLUGINS.md):
# cmake --install of this build into a temporary prefix, the layout, the
# example plugin built out of tree against it with its own tests, the
# installed sg eval and sgd (through the systemd unit's command line) on the
# example cell. It installs what the build made, so it runs after a full
# build (scripts/test builds everything first); a target not built fails it.
add_test(NAME install_and_plugin_sdk
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install_and_sdk.sh
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND} ${CMAKE_CTEST_COMMAND})
set_tests_properties(install_and_plugin_sdk PROPERTIES TIMEOUT 240 LABELS "install;dds")

# The engine and the plugins alone (SG_WITH_DDS, SG_WITH_MUJOCO, SG_WITH_TOOLS
# off): what a plugin author or an embedded target builds.
add_test(NAME core_and_plugins_build_alone
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_core_alone.sh
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/core-alone ${CMAKE_COMMAND})
set_tests_properties(core_and_plugins_build_alone PROPERTIES TIMEOUT 900 LABELS "install")
