/* The plugin ABI is real C: <sg/plugin.h> compiles as strict C11 (no GNU
 * extensions, -Wpedantic, warnings as errors), and a C plugin's view of the
 * structs has the layout the header documents (LP64). The test is the build
 * and this main's exit status. */
#include <sg/plugin.h>

#include <stddef.h>
#include <stdio.h>

static int32_t evaluate_never(const void* instance, sg_relation_index relation_index, sg_mode mode,
                              const sg_object_view* subject, const sg_object_view* object, const sg_host* host) {
  (void)instance, (void)relation_index, (void)mode, (void)subject, (void)object, (void)host;
  return SG_DOES_NOT_HOLD;
}

static int32_t create_static(const sg_param_value* values, uint32_t value_count, const sg_create_host* host,
                             void** instance, char* err, size_t err_size) {
  static int no_state;
  (void)values, (void)value_count, (void)host, (void)err, (void)err_size;
  *instance = &no_state;
  return SG_OK;
}

static const sg_relation_spec kRelations[] = {{"c_relation"}};
static const sg_plugin kPlugin = {SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "c_plugin", "test", SG_KIND_ATTRIBUTE,
                                  1, kRelations, 0, NULL, create_static, evaluate_never, NULL, NULL, NULL};

#define EXPECT(cond)                                 \
  do {                                               \
    if (!(cond)) {                                   \
      (void)fprintf(stderr, "failed: %s\n", #cond); \
      ++failures;                                    \
    }                                                \
  } while (0)

int main(void) {
  int failures = 0;
  EXPECT(kPlugin.abi_version == 2u);
  EXPECT(sizeof(sg_mode) == 4 && sizeof(sg_shape) == 4 && sizeof(sg_contact_status) == 4 && sizeof(sg_unit) == 4);
#if UINTPTR_MAX == 0xffffffffffffffffu
  EXPECT(sizeof(sg_plugin) == 96);
  EXPECT(offsetof(sg_plugin, kind) == 24 && offsetof(sg_plugin, params) == 48 && offsetof(sg_plugin, destroy) == 80);
  EXPECT(offsetof(sg_plugin, explain) == 88 && SG_PLUGIN_MIN_STRUCT_SIZE == 88);
  EXPECT(sizeof(sg_measure) == 40 && offsetof(sg_measure, unit) == 8 && offsetof(sg_measure, value) == 16 &&
         offsetof(sg_measure, met) == 32);
  EXPECT(sizeof(sg_explanation) == 296 && offsetof(sg_explanation, measures) == 8 &&
         offsetof(sg_explanation, text) == 168);
  EXPECT(sizeof(sg_object_view) == 152);
  EXPECT(offsetof(sg_object_view, shape) == 4 && offsetof(sg_object_view, dims) == 24 &&
         offsetof(sg_object_view, is_gripper) == 144);
  EXPECT(sizeof(sg_param_spec) == 56 && offsetof(sg_param_spec, default_create) == 16);
#endif
  EXPECT(SG_CONTACT_ERROR < 0 && SG_CONTACT_FOUND == 1 && SG_CONTACT_NONE == 0);
  return failures == 0 ? 0 : 1;
}
