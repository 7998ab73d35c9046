# cmake --install <build> [--prefix P]: what a cell machine needs, and the SDK
# for plugins built out of tree (docs/DEPLOYMENT.md, docs/PLUGINS.md).
#
#   P/bin/                      sg, sgd, sg-sim, sg-perf, sg-latency, sg-plugin-check, sg-bridge-tcp
#   P/lib/sg/plugins/           the built-in plugins, <name>.so
#   P/share/sg/                 thesis_cell.toml, thesis_actions.toml, tables/, scenarios/, dds/*.xml,
#                               examples/plugins/inside/ (the plugin SDK's example)
#   P/include/sg/plugin.h       the plugin C ABI
#   P/include/sg/plugin_sdk.hpp the C++ plugin SDK (header-only, on plugin.h)
#   P/include/sg/client.hpp     the client library of cobot programs (docs/CLIENT.md)
#   P/lib/libsg_client.so*      (CMAKE_INSTALL_LIBDIR) its shared library, sg::client
#   P/lib/python3/dist-packages/sg.*.so   import sg, the same client for Python
#   P/lib/cmake/sg/             sgConfig.cmake, sgConfigVersion.cmake, sgTargets.cmake,
#                               sg_add_plugin.cmake: find_package(sg) -> sg::plugin_api,
#                               sg::client
#   P/lib/systemd/system/       sgd@.service (ExecStart = P/bin/sgd)
#   P/lib/sysusers.d/sg.conf    the unprivileged user `sg` the unit runs as
#   P/share/doc/sg/             README and docs
#
# Included at the end of the top-level CMakeLists.txt, when every target of
# every subdirectory exists (install(TARGETS) of them is fine since CMake 3.13).
#
# The executables find their plugins and default config relative to
# themselves, at <exe dir>/../lib/sg/plugins (sg::default_plugin_dir_for) and
# <exe dir>/../share/sg (sg::cli::default_cell_config) — in the build tree and
# in any prefix alike. So the plugin directory stays lib/sg/plugins even where
# GNUInstallDirs would put libraries in lib/<multiarch> (as systemd keeps
# lib/systemd), and the layout below is checked to keep those paths true.

include(CMakePackageConfigHelpers)

set(SG_INSTALL_PLUGINDIR "lib/sg/plugins")
set(SG_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/sg")
set(SG_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/sg" CACHE STRING
    "Where find_package(sg) finds sgConfig.cmake, relative to the prefix")
set(SG_INSTALL_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING
    "Where sgd@.service is installed (relative to the prefix, or absolute, e.g. /etc/systemd/system)")
set(SG_INSTALL_SYSUSERSDIR "lib/sysusers.d" CACHE STRING
    "Where the sysusers.d file creating the user 'sg' is installed (relative to the prefix, or absolute)")
set(SG_SYSTEMD_CONFIG_DIR "/etc/sg" CACHE PATH
    "Where sgd@.service reads <instance>.toml, <instance>.env and dds.xml")

# The run-time lookups are relative to the executable: check that this
# layout keeps them true, for any prefix given at install time.
foreach(dir IN ITEMS CMAKE_INSTALL_BINDIR CMAKE_INSTALL_DATADIR)
  if(IS_ABSOLUTE "${${dir}}")
    message(FATAL_ERROR "${dir}=${${dir}}: sg's executables find their plugins and configs relative "
                        "to themselves, so ${dir} must be relative to the prefix")
  endif()
endforeach()
file(RELATIVE_PATH _sg_bin_to_plugins "/prefix/${CMAKE_INSTALL_BINDIR}" "/prefix/${SG_INSTALL_PLUGINDIR}")
file(RELATIVE_PATH _sg_bin_to_data "/prefix/${CMAKE_INSTALL_BINDIR}" "/prefix/${SG_INSTALL_DATADIR}")
if(NOT _sg_bin_to_plugins STREQUAL "../lib/sg/plugins" OR NOT _sg_bin_to_data STREQUAL "../share/sg")
  message(FATAL_ERROR "CMAKE_INSTALL_BINDIR=${CMAKE_INSTALL_BINDIR}, CMAKE_INSTALL_DATADIR=${CMAKE_INSTALL_DATADIR}: "
                      "the executables look for <bin>/../lib/sg/plugins and <bin>/../share/sg, but this layout "
                      "puts them at <bin>/${_sg_bin_to_plugins} and <bin>/${_sg_bin_to_data}")
endif()

# --- runtime: the executables -------------------------------------------------
set(_sg_programs)
# Those that are built: sg-perf and sg-plugin-check not in a sanitizer build,
# the DDS tools only with SG_WITH_DDS, sg-sim only with SG_WITH_MUJOCO.
foreach(_sg_optional IN ITEMS sg sgd sg-sim sg-latency sg-perf sg-plugin-check sg-bridge-tcp)
  if(TARGET ${_sg_optional})
    list(APPEND _sg_programs ${_sg_optional})
  endif()
endforeach()
install(TARGETS ${_sg_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# --- plugins: every plugin the sg_plugins target builds -----------------------
get_property(_sg_builtin_plugins TARGET sg_plugins PROPERTY MANUALLY_ADDED_DEPENDENCIES)
if(NOT _sg_builtin_plugins)
  message(FATAL_ERROR "install.cmake: the target sg_plugins lists no plugins")
endif()
install(TARGETS ${_sg_builtin_plugins} LIBRARY DESTINATION ${SG_INSTALL_PLUGINDIR} COMPONENT runtime)

# --- config: the default cell and what it and the scripts name ----------------
install(FILES ${PROJECT_SOURCE_DIR}/config/thesis_cell.toml ${PROJECT_SOURCE_DIR}/config/thesis_actions.toml DESTINATION ${SG_INSTALL_DATADIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/tables DESTINATION ${SG_INSTALL_DATADIR} COMPONENT runtime
        FILES_MATCHING PATTERN "*.csv")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/scenarios DESTINATION ${SG_INSTALL_DATADIR} COMPONENT runtime
        FILES_MATCHING PATTERN "*.toml")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/dds DESTINATION ${SG_INSTALL_DATADIR} COMPONENT runtime
        FILES_MATCHING PATTERN "*.xml")

# --- sdk: the plugin ABI header, the SDK header, the CMake package, the example
# Only the C ABI and its header-only C++ SDK (<sg/plugin_sdk.hpp>, on the C
# ABI alone): the engine's C++ headers describe a static library with
# private dependencies (FCL, toml++) that is not installed, so they would
# promise what the install cannot keep.
install(FILES ${PROJECT_SOURCE_DIR}/core/include/sg/plugin.h ${PROJECT_SOURCE_DIR}/core/include/sg/plugin_sdk.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sg COMPONENT sdk)
install(TARGETS sg_plugin_api EXPORT sgTargets COMPONENT sdk)
# The client library (docs/CLIENT.md): its header names no DDS type, and the
# library links sg::dds (static) privately; only libddsc is left to find at
# link time, which sgConfig.cmake does (find_dependency(CycloneDDS)).
if(TARGET sg_client)
  install(FILES ${PROJECT_SOURCE_DIR}/client/include/sg/client.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sg
          COMPONENT sdk)
  install(TARGETS sg_client EXPORT sgTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT sdk)
  set(SG_WITH_CLIENT ON)
else()
  set(SG_WITH_CLIENT OFF)
endif()
set(SG_INSTALL_PYTHONDIR "lib/python3/dist-packages" CACHE STRING
    "Where import sg's module is installed (relative to the prefix, or absolute)")
if(TARGET sg_python)
  install(TARGETS sg_python LIBRARY DESTINATION ${SG_INSTALL_PYTHONDIR} COMPONENT runtime)
endif()
install(EXPORT sgTargets NAMESPACE sg:: FILE sgTargets.cmake DESTINATION ${SG_INSTALL_CMAKEDIR} COMPONENT sdk)

file(STRINGS ${PROJECT_SOURCE_DIR}/core/include/sg/plugin.h _sg_abi_line
     REGEX "^#define SG_PLUGIN_ABI_VERSION [0-9]+u?$")
string(REGEX REPLACE "^#define SG_PLUGIN_ABI_VERSION ([0-9]+)u?$" "\\1" SG_PLUGIN_ABI_VERSION "${_sg_abi_line}")
if(NOT SG_PLUGIN_ABI_VERSION MATCHES "^[0-9]+$")
  message(FATAL_ERROR "install.cmake: no '#define SG_PLUGIN_ABI_VERSION <n>u' in core/include/sg/plugin.h")
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sgConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/sgConfig.cmake
  INSTALL_DESTINATION ${SG_INSTALL_CMAKEDIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR SG_INSTALL_PLUGINDIR SG_INSTALL_DATADIR)
# The loader checks the plugin ABI version exactly, whatever the package
# version; sg::client is a binary of this architecture.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/sgConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/cmake/sgConfig.cmake
  ${PROJECT_BINARY_DIR}/cmake/sgConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/sg_add_plugin.cmake
  DESTINATION ${SG_INSTALL_CMAKEDIR} COMPONENT sdk)

install(FILES
  ${PROJECT_SOURCE_DIR}/examples/plugins/inside/CMakeLists.txt
  ${PROJECT_SOURCE_DIR}/examples/plugins/inside/README.md
  ${PROJECT_SOURCE_DIR}/examples/plugins/inside/inside.cpp
  ${PROJECT_SOURCE_DIR}/examples/plugins/inside/test_inside.cpp
  ${PROJECT_SOURCE_DIR}/examples/plugins/inside/check_eval.cmake
  ${PROJECT_SOURCE_DIR}/examples/plugins/inside/cell.toml
  ${PROJECT_SOURCE_DIR}/examples/plugins/inside/tray_poses.jsonl
  DESTINATION ${SG_INSTALL_DATADIR}/examples/plugins/inside COMPONENT sdk)

# --- systemd: the unit, with ExecStart at the sgd of the prefix installed to --
# The prefix is known only at install time (cmake --install --prefix P), so
# the unit is configured then, into the build tree, and installed from there.
set(_sg_unit_generated ${PROJECT_BINARY_DIR}/packaging/systemd/sgd@.service)
install(CODE "
  set(SG_SGD_EXECUTABLE \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/sgd\")
  set(SG_DOC_DIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  set(SG_SYSTEMD_CONFIG_DIR \"${SG_SYSTEMD_CONFIG_DIR}\")
  configure_file(\"${PROJECT_SOURCE_DIR}/packaging/systemd/sgd@.service.in\" \"${_sg_unit_generated}\" @ONLY)
" COMPONENT systemd)
install(FILES ${_sg_unit_generated} DESTINATION ${SG_INSTALL_SYSTEMD_UNITDIR} COMPONENT systemd)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/systemd/sg.sysusers.conf
        DESTINATION ${SG_INSTALL_SYSUSERSDIR} RENAME sg.conf COMPONENT systemd)

# --- docs ---------------------------------------------------------------------
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime
        FILES_MATCHING PATTERN "*.md" PATTERN "*.png")
