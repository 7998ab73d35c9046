# sg::io, shared by the tools: the pose-log format (docs/SEMANTICS.md "Pose
# log"), graph printing (docs/SEMANTICS.md "Commands"), the cell-input check,
# exact time text, small command-line helpers, and MCAP files
# (sg/io/mcap.hpp). Included as <sg/io/...>.
add_library(sg_io STATIC
  src/cell_input.cpp
  src/cli.cpp
  src/command_line.cpp
  src/cycle_input.cpp
  src/mcap.cpp
  src/pose_log.cpp
  src/graph_format.cpp
  src/text.cpp src/time_text.cpp
)
add_library(sg::io ALIAS sg_io)
target_include_directories(sg_io PUBLIC include)
target_link_libraries(sg_io PUBLIC sg::core CLI11::CLI11 PRIVATE sg_warnings nlohmann_json::nlohmann_json PkgConfig::ZSTD)
# The source tree's config/ is a fallback for executables in the build tree only
# (SG_BUILD_BIN_DIR); an installed one finds <bin>/../share/sg (sg/io/cli.hpp).
target_compile_definitions(sg_io PRIVATE SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           SG_BUILD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
