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
# The engine and the plugins need only Eigen, FCL and toml++: a plugin author
# or an embedded target may turn the rest off (docs/ARCHITECTURE.md "Layout").
option(SG_WITH_DDS "Build the DDS edge and what needs it: sgd, the sg tools, sg-bridge-tcp, sg-latency (Cyclone DDS)" ON)
option(SG_WITH_MUJOCO "Build sg-sim, whose second backend is MuJoCo (libmujoco-dev)" ON)
# sg::io and sg-perf: the pose log, graph text and command lines (nlohmann_json, CLI11).
option(SG_WITH_TOOLS "Build sg::io and sg-perf (nlohmann_json, CLI11)" ON)
if(SG_BUILD_TESTS AND NOT (SG_WITH_DDS AND SG_WITH_MUJOCO AND SG_WITH_TOOLS))
  message(FATAL_ERROR "The tests need every part: with SG_WITH_DDS, SG_WITH_MUJOCO or SG_WITH_TOOLS off, "
                      "configure with -DSG_BUILD_TESTS=OFF")
endif()
if((SG_WITH_DDS OR SG_WITH_MUJOCO) AND NOT SG_WITH_TOOLS)
  message(FATAL_ERROR "SG_WITH_DDS and SG_WITH_MUJOCO need SG_WITH_TOOLS (sg::io)")
endif()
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
find_package(Threads REQUIRED)
if(SG_WITH_TOOLS)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 2 REQUIRED)   # every executable's command line (sg/io/command_line.hpp)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)   # MCAP chunks (sg/io/mcap.hpp)
  # cpp-httplib (Debian's libcpp-httplib-dev): sg web's HTTP server, and its test's client.
  pkg_check_modules(httplib REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
endif()
if(SG_WITH_DDS)
  find_package(CycloneDDS 0.10 REQUIRED)
endif()

# Install directories (bin, include, share, ...); the layout is cmake/install.cmake's.
include(GNUInstallDirs)

include(cmake/sg_add_plugin.cmake)
set(SG_PLUGIN_COMMON_LIBRARIES sg_warnings)   # every in-tree plugin builds with the project's warnings

add_subdirectory(core)
add_subdirectory(conditions)  # sg::conditions, <sg/conditions/...>: the condition language
add_subdirectory(plugins)
if(SG_WITH_TOOLS)
  add_subdirectory(io)        # sg::io, <sg/io/...>: pose log, graph text, cell input
  add_subdirectory(demonstration)  # sg::demonstration, <sg/demonstration/...>: demonstrations cut into actions
  add_subdirectory(tools/alloc_probe)   # the allocation probe of sg-perf, sg-plugin-check and the tests
endif()
if(SG_WITH_DDS)
  add_subdirectory(idl)
  add_subdirectory(dds)       # sg::dds, <sg/dds/...>: the DDS edge
  add_subdirectory(client)    # sg::client, <sg/client.hpp>, import sg: for cobot programs
  add_subdirectory(tools)     # sg, sgd, sg-plugin-check
endif()
add_subdirectory(sources)     # sg-sim (SG_WITH_MUJOCO), sg-bridge-tcp (SG_WITH_DDS)
if(SG_WITH_TOOLS)
  add_subdirectory(perf)      # sg-perf; sg-latency with SG_WITH_DDS
endif()

if(SG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# cmake --install: binaries, plugins, configs, headers, the CMake package and
# the systemd unit (docs/DEPLOYMENT.md). Last, so that every target exists.
include(cmake/install.cmake)
