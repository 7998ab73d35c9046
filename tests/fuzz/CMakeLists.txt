# libFuzzer targets (SG_FUZZ=ON, clang; the 'fuzz' preset): the pose-log
# reader, the cell-config loader, sgd's input path from CDR bytes to step(),
# sg-bridge-tcp's de-framer and frame parser, and the MCAP reader with the
# poses it decodes. Each runs as a test for SG_FUZZ_SECONDS from its seed corpus
# (corpus/<target>, kept in the repository; what the run finds is kept in
# the build tree), and every input in regressions/<target> — each one a crash
# found once — runs as a test of its own.
set(SG_FUZZ_SECONDS 20 CACHE STRING "How long each fuzz target runs in ctest, seconds")

set(sg_fuzz_common_defs
  SG_FUZZ_CELL_CONFIG="${PROJECT_SOURCE_DIR}/config/thesis_cell.toml"
  SG_FUZZ_PLUGIN_DIR="${SG_PLUGIN_OUTPUT_DIR}"
  SG_FUZZ_BRIDGE_MAP="${PROJECT_SOURCE_DIR}/sources/pyrep/thesis_cell_map.toml")

function(sg_add_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE sg_bridge sg_dds sg_io sg::core sg_msgs CycloneDDS::ddsc sg_warnings)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(fuzz_${name} PRIVATE ${sg_fuzz_common_defs})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_${name} sg_plugins)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  # -print_final_stats: executions and coverage in the test's output.
  add_test(NAME fuzz.${name}
           COMMAND fuzz_${name} -max_total_time=${SG_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10
                   -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 600 LABELS fuzz)
  file(GLOB regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
  foreach(input IN LISTS regressions)
    get_filename_component(input_name ${input} NAME)
    add_test(NAME fuzz.${name}.regression.${input_name} COMMAND fuzz_${name} ${input})
    set_tests_properties(fuzz.${name}.regression.${input_name} PROPERTIES LABELS fuzz)
  endforeach()
endfunction()

sg_add_fuzz_target(pose_log)
sg_add_fuzz_target(cell_config)
sg_add_fuzz_target(pose_sample)
sg_add_fuzz_target(bridge_frame)
sg_add_fuzz_target(mcap)

add_custom_target(sg_fuzzers DEPENDS fuzz_pose_log fuzz_cell_config fuzz_pose_sample fuzz_bridge_frame fuzz_mcap)

# The seed corpus of fuzz_pose_sample, written once by hand (see make_seeds.cpp).
add_executable(sg_fuzz_make_seeds make_seeds.cpp)
target_link_libraries(sg_fuzz_make_seeds PRIVATE sg_dds sg_io sg_msgs CycloneDDS::ddsc sg_warnings)
target_include_directories(sg_fuzz_make_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
