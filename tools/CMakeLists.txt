# Shared by the tools: the pose-log format (SPEC §5), graph printing (SPEC §6)
# and small command-line helpers.
add_library(sg_io STATIC
  common/cli.cpp
  common/pose_log.cpp
  common/graph_format.cpp
)
target_include_directories(sg_io PUBLIC common)
target_link_libraries(sg_io PUBLIC sg::core PRIVATE sg_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(sg_io PRIVATE SG_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(sg sg/main.cpp sg/eval.cpp)
target_link_libraries(sg PRIVATE sg_io sg::core sg_warnings)
