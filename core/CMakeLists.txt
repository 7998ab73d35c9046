# The plugin ABI: a C header and the header-only C++ SDK on it, nothing to link.
add_library(sg_plugin_api INTERFACE)
add_library(sg::plugin_api ALIAS sg_plugin_api)
target_include_directories(sg_plugin_api INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(sg_plugin_api INTERFACE cxx_std_20)  # <sg/plugin_sdk.hpp>; C stays C11
# Installed as sg::plugin_api by cmake/install.cmake (find_package(sg)).
set_target_properties(sg_plugin_api PROPERTIES EXPORT_NAME plugin_api)

# The reader layer over toml++ that every TOML reader uses (the cell config,
# sg-sim's scenario, sg-bridge-tcp's map): sg/config/toml_reader.hpp.
add_library(sg_toml_reader STATIC src/config/toml_reader.cpp src/config/suggest.cpp)
add_library(sg::toml_reader ALIAS sg_toml_reader)
target_include_directories(sg_toml_reader PUBLIC include)
target_link_libraries(sg_toml_reader PUBLIC tomlplusplus::tomlplusplus PRIVATE sg_warnings)

# The engine. FCL stays private: no public header includes it.
add_library(sg_core STATIC
  src/config/cell_config.cpp
  src/config/csv_tables.cpp
  src/plugin/plugin_loader.cpp
  src/engine/cell_model.cpp
  src/engine/explain.cpp
  src/engine/host_services.cpp
  src/engine/pose.cpp
  src/engine/sample_check.cpp
  src/engine/scene_state.cpp
  src/engine/step.cpp
  src/geometry/faces.cpp
  src/geometry/support.cpp
  src/geometry/geometry_world.cpp
  src/graph/triplet_pool.cpp
  src/rt/pose_mailbox.cpp
  src/rt/realtime.cpp
)
add_library(sg::core ALIAS sg_core)
target_include_directories(sg_core PUBLIC include PRIVATE src)
target_link_libraries(sg_core
  PUBLIC sg_plugin_api sg_toml_reader
  PRIVATE sg_warnings fcl Eigen3::Eigen ${CMAKE_DL_LIBS} Threads::Threads)
