// fake_abi1 — a plugin as it was built against sg's plugin.h of ABI 1 (the
// descriptor's layout of that version, written out here because the header
// now has ABI 2): the loader must refuse it with a sentence that names the
// file, its version 1 and how to rebuild it.
#include <sg/plugin.h>

namespace {

// ABI 1's descriptor: bare uint32_t for the kind, a void* instance
// everywhere, a create host that was the full sg_host.
struct AbiOnePlugin {
  uint32_t abi_version;
  uint32_t struct_size;
  const char* name;
  const char* version;
  uint32_t kind;
  uint32_t relation_count;
  const sg_relation_spec* relations;
  uint32_t param_count;
  const sg_param_spec* params;
  int32_t (*create)(const sg_param_value*, uint32_t, const void*, void**, char*, size_t);
  int32_t (*evaluate)(void*, uint32_t, uint32_t, const sg_object_view*, const sg_object_view*, const void*);
  double (*reach)(void*, uint32_t);
  void (*destroy)(void*);
};

int32_t create_v1(const sg_param_value* /*values*/, uint32_t /*value_count*/, const void* /*host*/,
                  void** instance, char* /*err*/, size_t /*err_size*/) noexcept {
  static int no_state = 0;
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = &no_state;
  return SG_OK;
}

int32_t evaluate_v1(void* /*instance*/, uint32_t /*relation*/, uint32_t /*mode*/, const sg_object_view* /*subject*/,
                    const sg_object_view* /*object*/, const void* /*host*/) noexcept {
  return SG_DOES_NOT_HOLD;
}

double reach_v1(void* /*instance*/, uint32_t /*relation*/) noexcept { return 0.0; }
void destroy_v1(void* /*instance*/) noexcept {}

constexpr sg_relation_spec kRelations[] = {{"abi_one"}};
constexpr AbiOnePlugin kPlugin = {
    1u, sizeof(AbiOnePlugin), "fake_abi1", "test", 1u /* attribute */, 1, kRelations, 0, nullptr,
    create_v1, evaluate_v1, reach_v1, destroy_v1,
};

}  // namespace

// NOT real-time. The entry returns the same pointer type as ever; what it
// points to is of the older layout, which only abi_version tells.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept {
  return reinterpret_cast<const sg_plugin*>(&kPlugin);  // NOLINT: an ABI-1 descriptor, on purpose
}
