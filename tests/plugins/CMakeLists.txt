# Fake plugins for the loader tests (ros2_control style: fakes through the
# real loader). They build into their own directory, never into
# ${SG_PLUGIN_OUTPUT_DIR}, so no cell can load them by accident.
set(SG_TEST_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/sg/test_plugins)

set(SG_FAKE_PLUGINS
  fake_good
  fake_bands   # the engine's own rules: exclusive attributes, net changes
  fake_wrong_abi
  fake_abi1    # built against ABI 1: refused with how to rebuild it
  fake_minimal # no reach, no destroy (both optional)
  fake_small_struct
  fake_before_explain  # ABI 2 before explain was appended: loads, explains nothing
  fake_no_entry
  fake_bad_params
  fake_null_evaluate
  # for sg plugin-check: descriptors the loader accepts, evaluate breaking one rule
  fake_allocates
  fake_nondeterministic
  fake_crashes
  fake_evaluate_error
  fake_explain_disagrees     # explain answers otherwise than evaluate
  fake_explain_unterminated  # explain leaves its text without a NUL
  fake_explain_overflow      # explain counts more measures than fit
  fake_wrong_reach           # a predicate that holds beyond the reach it declares
  fake_pair                  # two plugins in one .so (sg_plugin_entries): raised, level_with
)

foreach(fake IN LISTS SG_FAKE_PLUGINS)
  add_library(${fake} MODULE ${fake}.cpp)
  target_link_libraries(${fake} PRIVATE sg::plugin_api sg_warnings)
  set_target_properties(${fake} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${fake}
    LIBRARY_OUTPUT_DIRECTORY ${SG_TEST_PLUGIN_OUTPUT_DIR}
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
endforeach()

# A file with a plugin's name that is no shared object at all: dlopen fails.
file(WRITE ${SG_TEST_PLUGIN_OUTPUT_DIR}/not_a_plugin.so
     "This is a text file named like a plugin; the loader must refuse it.\n")

# Build every fake with one target: add_dependencies(<test> sg_test_plugins).
add_custom_target(sg_test_plugins)
add_dependencies(sg_test_plugins ${SG_FAKE_PLUGINS})

# For tests/: target_compile_definitions(<test> PRIVATE SG_TEST_PLUGIN_DIR="${SG_TEST_PLUGIN_DIR}")
set(SG_TEST_PLUGIN_DIR ${SG_TEST_PLUGIN_OUTPUT_DIR} PARENT_SCOPE)
