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
  # A plugin runs on the cycle path: with no build type CMake compiles it
  # without optimisation (-O0), several times slower than sg's own plugins,
  # and nothing would say so. Then it is built as RelWithDebInfo, this
  # target only; a build type the user sets (Debug included) is kept.
  get_property(multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(NOT multi_config AND NOT CMAKE_BUILD_TYPE)
    separate_arguments(optimised NATIVE_COMMAND "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
    target_compile_options(${name} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${optimised}>)
    separate_arguments(optimised_c NATIVE_COMMAND "${CMAKE_C_FLAGS_RELWITHDEBINFO}")
    target_compile_options(${name} PRIVATE $<$<COMPILE_LANGUAGE:C>:${optimised_c}>)
    message(STATUS "sg_add_plugin(${name}): no CMAKE_BUILD_TYPE set, so built optimised as RelWithDebInfo "
                   "(${CMAKE_CXX_FLAGS_RELWITHDEBINFO}), as sg's own plugins are, in C++20 (sg::plugin_api "
                   "requires it); -DCMAKE_BUILD_TYPE=Debug for a debug build")
  endif()
endfunction()
