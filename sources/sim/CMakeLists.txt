# The scenario player (docs/SEMANTICS.md "Commands"): a library, so that the unit tests drive the
# very code sg-sim runs, and the executable around it. Two backends on one
# plan: the kinematic player and MuJoCo (--backend mujoco, a required
# dependency: Debian's libmujoco-dev, whose CMake target needs libqhull-dev).
find_package(mujoco REQUIRED)

add_library(sg_sim STATIC
  src/scenario.cpp
  src/plan.cpp
  src/player.cpp
  src/mujoco_backend.cpp
  src/shape_footprint.cpp
  src/cell_types.cpp
)
target_include_directories(sg_sim PUBLIC include PRIVATE src)
target_link_libraries(sg_sim
  PUBLIC sg_io sg::core Eigen3::Eigen mujoco::mujoco
  PRIVATE sg_warnings sg::toml_reader)

add_executable(sg-sim src/main.cpp)
target_link_libraries(sg-sim PRIVATE sg_sim sg_io sg::core sg_warnings
                      tomlplusplus::tomlplusplus Eigen3::Eigen)
# --publish: the scenario as a live pose source over DDS (docs/DDS.md).
target_link_libraries(sg-sim PRIVATE sg_dds)
