# The plugins shipped with sg (the vocabulary of docs/SEMANTICS.md). Each builds <name>.so into
# ${SG_PLUGIN_OUTPUT_DIR} through sg_add_plugin, on the installed SDK header <sg/plugin_sdk.hpp>
# (sg::plugin_api) as a plugin out of tree does.

# Geometry only holding needs (header-only, not part of the ABI, not installed).
add_library(sg_plugin_support INTERFACE)
target_include_directories(sg_plugin_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

add_subdirectory(orientation)
add_subdirectory(gripper_state)
add_subdirectory(holding)
add_subdirectory(on_top_of)
add_subdirectory(close_to)
add_subdirectory(derived)

# One target that builds them all, for tests that load the plugins from disk.
add_custom_target(sg_plugins)
add_dependencies(sg_plugins orientation gripper_state holding on_top_of close_to derived)
