# sg_add_plugin(<name> SOURCES <files...> [LIBRARIES <libs...>])
#
# Builds a plugin as a shared object named <name>.so (no "lib" prefix: the
# loader looks for exactly `<name>.so`, the name a cell config's
# `[[plugin]] name = "<name>"` gives), exporting only sg_plugin_entry.
#
# One definition for both users:
#   - in this tree (included by the top-level CMakeLists.txt), and
#   - out of tree, after find_package(sg) (installed beside sgConfig.cmake).
#
# It links the C ABI target sg::plugin_api (headers only, nothing to link:
# <sg/plugin.h> and the C++ SDK <sg/plugin_sdk.hpp>, docs/PLUGINS.md) and the
# plugin's own LIBRARIES privately. Two variables change what it does:
#   SG_PLUGIN_OUTPUT_DIR       where the .so is written (default: CMake's own,
#                              CMAKE_LIBRARY_OUTPUT_DIRECTORY or the current
#                              binary directory). The sg tree sets it to
#                              build/lib/sg/plugins (docs/SEMANTICS.md "Commands").
#   SG_PLUGIN_COMMON_LIBRARIES linked into every plugin (the sg tree sets it to
#                              its warning flags; out of tree it is empty).
function(sg_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sg_add_plugin(${name}): unexpected arguments '${ARG_UNPARSED_ARGUMENTS}' "
                        "(expected: sg_add_plugin(<name> SOURCES <files...> [LIBRARIES <libs...>]))")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "sg_add_plugin(${name}): no SOURCES given")
  endif()
  if(NOT name MATCHES "^[A-Za-z_][A-Za-z0-9_]*$")
    message(FATAL_ERROR "sg_add_plugin(${name}): a plugin name is an identifier "
                        "(letters, digits, '_'), the name a cell config loads it by")
  endif()
  if(NOT TARGET sg::plugin_api)
    message(FATAL_ERROR "sg_add_plugin(${name}): no target sg::plugin_api; call find_package(sg) first")
  endif()
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sg::plugin_api ${SG_PLUGIN_COMMON_LIBRARIES} ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    SUFFIX ".so"
    OUTPUT_NAME ${name}
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(SG_PLUGIN_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SG_PLUGIN_OUTPUT_DIR})
  endif()
endfunction()
