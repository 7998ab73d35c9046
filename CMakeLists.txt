cmake_minimum_required(VERSION 3.25)
project(sg VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "A real-time semantic scene graph for robot cells")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SG_WERROR "Treat warnings as errors" OFF)
option(SG_BUILD_TESTS "Build the tests" ON)
include(cmake/sanitizers.cmake)   # SG_SANITIZE, SG_FUZZ

# docs/SEMANTICS.md "Commands": executables in build/bin, plugins in build/lib/sg/plugins.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(SG_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/sg/plugins)

add_library(sg_warnings INTERFACE)
target_compile_options(sg_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${SG_WERROR}>:-Werror>)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)   # every executable's command line (sg/io/command_line.hpp)
find_package(Threads REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)

# Install directories (bin, include, share, ...); the layout is cmake/install.cmake's.
include(GNUInstallDirs)

include(cmake/sg_add_plugin.cmake)
set(SG_PLUGIN_COMMON_LIBRARIES sg_warnings)   # every in-tree plugin builds with the project's warnings

add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(io)        # sg::io, <sg/io/...>: pose log, graph text, cell input
add_subdirectory(idl)
add_subdirectory(dds)       # sg::dds, <sg/dds/...>: the DDS edge
add_subdirectory(tools)     # sg, sgd, sg-plugin-check
add_subdirectory(sources)   # sg-sim, sg-bridge-tcp
add_subdirectory(perf)

if(SG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# cmake --install: binaries, plugins, configs, headers, the CMake package and
# the systemd unit (docs/DEPLOYMENT.md). Last, so that every target exists.
include(cmake/install.cmake)
