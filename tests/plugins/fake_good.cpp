// fake_good — a valid attribute plugin for loader tests: relation `always`
// holds for every object; one UPPER parameter `level` (1 / 2, range [0, 10])
// that it accepts and ignores, so tests can exercise parameter validation.
#include <sg/plugin.h>

#include <cstdio>
#include <new>

namespace {

constexpr sg_relation_spec kRelations[] = {{"always"}};
constexpr sg_param_spec kParams[] = {
    {"level", SG_PARAM_UPPER, 1.0, 2.0, 0.0, 10.0, "a threshold that decides nothing"},
};

struct FakeGood {
  sg_param_value level;
};

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_create_host* /*host*/,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  if (value_count != 1 || values == nullptr) {
    if (err != nullptr && err_size > 0) {
      std::snprintf(err, err_size, "fake_good: expected 1 parameter value, got %u", value_count);
    }
    return SG_ERR_PARAM;
  }
  *instance = new (std::nothrow) FakeGood{values[0]};
  return *instance == nullptr ? SG_ERR_NOMEM : SG_OK;
}

// REAL-TIME.
int32_t evaluate(const void* instance, sg_relation_index relation, sg_mode /*mode*/,
                 const sg_object_view* subject, const sg_object_view* /*object*/,
                 const sg_host* /*host*/) noexcept {
  if (instance == nullptr || subject == nullptr || relation != 0) return SG_ERR_STATE;
  return SG_HOLDS;
}

// NOT real-time.
double reach(const void* /*instance*/, sg_relation_index /*relation_index*/) noexcept { return 0.0; }

// NOT real-time.
void destroy(void* instance) noexcept { delete static_cast<FakeGood*>(instance); }

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_good", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 1, kParams, create, evaluate, reach, destroy, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
