# sg-bridge-tcp: a TCP pose server (PyRep/CoppeliaSim, a robot) as a live
# pose source on DDS (docs/BRIDGE.md). The library holds what needs no
# socket — the map, the de-framer, the frame parser, Euler conventions — so
# that unit tests and a fuzzer drive the very code the bridge runs.
add_library(sg_bridge STATIC
  src/euler.cpp
  src/frame.cpp
  src/map.cpp
)
target_include_directories(sg_bridge PUBLIC include)
# sg_io: the exact reading of the time field (io/include/sg/io/time_text.hpp).
target_link_libraries(sg_bridge PUBLIC sg::core PRIVATE sg_io sg_warnings sg::toml_reader)

add_executable(sg-bridge-tcp src/main.cpp src/tcp_client.cpp)
target_link_libraries(sg-bridge-tcp PRIVATE sg_bridge sg_dds sg_io sg::core sg_warnings)
