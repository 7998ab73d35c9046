// fake_common — the body of the broken fake plugins: a valid attribute
// plugin (relation named by the includer, no parameters) whose descriptor the
// including file then spoils in exactly one way.
#ifndef SG_TESTS_PLUGINS_FAKE_COMMON_HPP
#define SG_TESTS_PLUGINS_FAKE_COMMON_HPP

#include <sg/plugin.h>


namespace fake {

// NOT real-time.
inline int32_t create_ok(const sg_param_value* /*values*/, uint32_t /*value_count*/,
                         const sg_create_host* /*host*/, void** instance, char* /*err*/,
                         size_t /*err_size*/) noexcept {
  static int no_state = 0;
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = &no_state;
  return SG_OK;
}

// REAL-TIME.
inline int32_t evaluate_never(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                              const sg_object_view* /*subject*/, const sg_object_view* /*object*/,
                              const sg_host* /*host*/) noexcept {
  return SG_DOES_NOT_HOLD;
}

// NOT real-time.
inline double reach_none(const void* /*instance*/, sg_relation_index /*relation_index*/) noexcept { return 0.0; }

// NOT real-time.
inline void destroy_none(void* /*instance*/) noexcept {}

}  // namespace fake

#endif  // SG_TESTS_PLUGINS_FAKE_COMMON_HPP
