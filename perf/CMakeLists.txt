# Benchmarks: harnesses that print figures, never timed tests.
add_executable(sg-latency latency/sg_latency.cpp)
target_link_libraries(sg-latency PRIVATE sg_dds sg_io sg_warnings)
