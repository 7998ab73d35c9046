# Counts heap allocations of armed threads; replaces the allocator of the
# executable that links it (tests and benchmarks only). An OBJECT library, so
# that the replacement malloc/new always land in the executable.
add_library(sg_alloc_probe OBJECT alloc_probe.cpp)
target_include_directories(sg_alloc_probe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(sg_alloc_probe PRIVATE -fno-builtin)
