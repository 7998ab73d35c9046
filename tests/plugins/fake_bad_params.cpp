// fake_bad_params — a valid descriptor (attribute `bad_params`, one UPPER
// parameter `level` 1 / 2 in [0, 10]) whose create rejects every
// configuration with SG_ERR_PARAM and a fixed sentence, so the loader's
// reporting of a plugin's own refusal can be tested.
#include <cstdio>

#include "fake_common.hpp"

namespace {

constexpr sg_relation_spec kRelations[] = {{"bad_params"}};
constexpr sg_param_spec kParams[] = {
    {"level", SG_PARAM_UPPER, 1.0, 2.0, 0.0, 10.0, "a threshold no value of which is accepted"},
};

// NOT real-time.
int32_t create_rejecting(const sg_param_value* /*values*/, uint32_t /*value_count*/,
                         const sg_create_host* /*host*/, void** instance, char* err,
                         size_t err_size) noexcept {
  if (instance != nullptr) *instance = nullptr;
  if (err != nullptr && err_size > 0) {
    std::snprintf(err, err_size, "%s", "fake_bad_params rejects every configuration, by design");
  }
  return SG_ERR_PARAM;
}

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_bad_params", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 1, kParams, create_rejecting, fake::evaluate_never, fake::reach_none,
    fake::destroy_none, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
