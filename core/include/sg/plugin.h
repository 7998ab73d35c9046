/*
 * sg plugin ABI — the C boundary between the engine and every attribute,
 * predicate and derived-attribute checker.
 *
 * A plugin is a shared object exporting exactly one symbol:
 *
 *     SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void);
 *
 * returning a pointer to a static, immutable descriptor. The loader checks
 * `abi_version` exactly and `struct_size` at least, then every other field; it
 * never guesses a version from NULL slots. No C++ exception may cross this
 * boundary: every function returns an integer status (negative = error).
 *
 * Phases:
 *   - create / destroy run at start-up and shut-down (NOT real-time): they may
 *     allocate and may fail.
 *   - evaluate runs on the cycle thread (REAL-TIME): no allocation, no lock,
 *     no system call, no I/O, bounded time. It must be deterministic: the same
 *     views give the same answer.
 *
 * Parameters are declared by the plugin (sg_param_spec) and validated by the
 * host's config loader (types, ranges, create/destroy order, unknown keys),
 * so that every plugin reports bad configuration the same way, with file and
 * line. The plugin receives resolved values in the order of its specs.
 */
#ifndef SG_PLUGIN_H
#define SG_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SG_PLUGIN_ABI_VERSION 1u

#if defined(__GNUC__)
#define SG_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define SG_PLUGIN_EXPORT
#endif

/* Status codes returned across the boundary. */
#define SG_OK 0
#define SG_ERR_PARAM (-1) /* create: parameters rejected (message in err) */
#define SG_ERR_NOMEM (-2) /* create: allocation failed */
#define SG_ERR_STATE (-3) /* evaluate: the request makes no sense (bug)   */

/* evaluate's answer (non-negative values). */
#define SG_HOLDS 1
#define SG_DOES_NOT_HOLD 0

typedef enum sg_plugin_kind {
  SG_KIND_ATTRIBUTE = 1, /* (x, a, x) from x's own state                  */
  SG_KIND_PREDICATE = 2, /* (a, p, b) from the pair's geometry            */
  SG_KIND_DERIVED = 3    /* (x, a, x) from the relations present in the graph */
} sg_plugin_kind;

/* Which threshold applies: create (strict) or destroy (loose). */
typedef enum sg_mode { SG_MODE_CREATE = 0, SG_MODE_DESTROY = 1 } sg_mode;

/* Shapes known to the host. Dimensions in sg_object_view.dims:
 *   BOX:      full edge lengths along body x, y, z
 *   CYLINDER: radius, height (axis body z), 0
 *   CONE:     base radius, height (axis body z, base at -h/2, apex at +h/2), 0
 *   SPHERE:   radius, 0, 0
 *   POINT:    a tool point (grippers): 0, 0, 0                                */
typedef enum sg_shape {
  SG_SHAPE_BOX = 1,
  SG_SHAPE_CYLINDER = 2,
  SG_SHAPE_CONE = 3,
  SG_SHAPE_SPHERE = 4,
  SG_SHAPE_POINT = 5
} sg_shape;

/* Parameter kinds.
 *   UPPER: a threshold the measured value must stay at or below to hold
 *          (a distance, an angle): create <= destroy is required.
 *   LOWER: a threshold the measured value must reach to hold (an overlap
 *          fraction): create >= destroy is required.
 *   NUMBER: one plain number (create == destroy).                             */
typedef enum sg_param_kind {
  SG_PARAM_UPPER = 1,
  SG_PARAM_LOWER = 2,
  SG_PARAM_NUMBER = 3
} sg_param_kind;

typedef struct sg_param_spec {
  const char* name;      /* key in the plugin's config table, e.g. "distance_m" */
  uint32_t kind;         /* sg_param_kind                                       */
  double default_create; /* used when the config omits the key                  */
  double default_destroy;
  double min;            /* inclusive range for both values                     */
  double max;
  const char* help;      /* one line for error messages and docs                */
} sg_param_spec;

typedef struct sg_param_value {
  double create;
  double destroy;
} sg_param_value;

/* A relation the plugin decides (one plugin may decide several, e.g. the
 * orientation plugin decides upright, on_a_side and upside_down). */
typedef struct sg_relation_spec {
  const char* name;
} sg_relation_spec;

/* Read-only view of one object, valid for the duration of one evaluate call. */
typedef struct sg_object_view {
  uint32_t index;        /* host's object index, for host services              */
  const char* id;        /* "cube_1"                                            */
  const char* type;      /* "cube"                                              */
  uint32_t shape;        /* sg_shape                                            */
  double dims[3];        /* see sg_shape                                        */
  double position[3];    /* bounding-box centre (or tool point), world, metres  */
  double rotation[9];    /* body-to-world rotation, row-major; column k is body axis k */
  int32_t is_gripper;    /* 1 for objects of shape POINT carrying a flag        */
  int32_t closed;        /* gripper flag (0 for non-grippers)                   */
} sg_object_view;

/* Result of the host's support-contact query (see sg_host.support_contact).
 * The support surfaces are the upper's surface that faces down and the
 * lower's that faces up: a flat face, or a curved surface (a sphere, a
 * cylinder lying on its side, a cone fallen on its slant) at its lowest /
 * highest region. docs/SEMANTICS.md "on_top_of" has the rules. */
typedef struct sg_support_contact {
  double gap;              /* metres, vertical: how far the upper would fall
                              straight down before its support surface touches
                              the lower's, where the two face each other; 0
                              when touching; negative: how far it reaches into
                              the lower one (pose noise, or not resting)      */
  double overlap_fraction; /* two faces: area(proj(bottom) ∩ proj(top)) /
                              the smaller area; a line (lying cylinder or
                              cone) on a face: its length over the face / the
                              smaller of its length and the face's width
                              along it; a point (a sphere), or two curved
                              surfaces: 1                                    */
  double bottom_tilt;      /* radians between upper's support normal and -z */
  double top_tilt;         /* radians between lower's support normal and +z */
} sg_support_contact;

/* Roles for derived queries. */
typedef enum sg_role { SG_ROLE_SUBJECT = 0, SG_ROLE_OBJECT = 1 } sg_role;

/* Services the host hands to evaluate. All are REAL-TIME safe and use the one
 * set of FCL objects the host keeps for every plugin. */
typedef struct sg_host {
  void* ctx;
  /* Distance in metres between the surfaces of objects a and b (0 when they
   * touch or overlap). Returns SG_OK or a negative status. */
  int32_t (*surface_distance)(void* ctx, uint32_t a, uint32_t b, double* out);
  /* Support contact of `upper` resting on `lower`: finds upper's bottom and
   * lower's top support surface (outward normal within max_tilt_rad of -z and
   * +z; for two curved surfaces, the normal where they meet too). Returns
   * SG_HOLDS with *out filled; SG_DOES_NOT_HOLD if either surface is
   * missing, they do not face each other (no overlap in vertical
   * projection), or lower is the one on top (along the vertical through the
   * contact, upper's middle is not above lower's); or a negative status. */
  int32_t (*support_contact)(void* ctx, uint32_t upper, uint32_t lower, double max_tilt_rad,
                             sg_support_contact* out);
  /* Derived plugins: the number of relational triplets with relation `relation`
   * (an id from relation_id) in which object x plays `role`, as the graph
   * stands now: the host evaluates derived attributes after this cycle's
   * pruning and creation. 0 for an unknown object or relation. */
  uint32_t (*count_relations)(void* ctx, uint32_t x, uint32_t relation, uint32_t role);
  /* Create time only (not real-time): the host id of a relation by name, or
   * UINT32_MAX when the cell has no such relation. Every plugin's relations
   * are registered before any plugin's create runs, so the answer does not
   * depend on the order of the plugins in the config. */
  uint32_t (*relation_id)(void* ctx, const char* name);
} sg_host;

typedef struct sg_plugin {
  uint32_t abi_version; /* SG_PLUGIN_ABI_VERSION                               */
  uint32_t struct_size; /* sizeof(sg_plugin) as the plugin was compiled        */
  const char* name;     /* must equal the name the config loads it by          */
  const char* version;  /* the plugin's own version, free text                 */
  uint32_t kind;        /* sg_plugin_kind                                      */
  uint32_t relation_count;
  const sg_relation_spec* relations;
  uint32_t param_count;
  const sg_param_spec* params;

  /* NOT real-time. values[i] belongs to params[i]. The host is valid for
   * relation_id only. On failure write a sentence into err (err_size bytes,
   * NUL-terminated) and return a negative status. */
  int32_t (*create)(const sg_param_value* values, uint32_t value_count, const sg_host* host,
                    void** instance, char* err, size_t err_size);

  /* REAL-TIME. `relation` indexes this plugin's relations[]. For attributes and
   * derived attributes `object` is NULL. Returns SG_HOLDS, SG_DOES_NOT_HOLD or a
   * negative status. */
  int32_t (*evaluate)(void* instance, uint32_t relation, uint32_t mode,
                      const sg_object_view* subject, const sg_object_view* object,
                      const sg_host* host);

  /* NOT real-time. The largest surface distance at which the relation can still
   * hold under its destroy threshold: the host's broadphase only pairs objects
   * closer than the largest reach. Attributes return 0. */
  double (*reach)(void* instance, uint32_t relation);

  /* NOT real-time. */
  void (*destroy)(void* instance);
} sg_plugin;

typedef const sg_plugin* (*sg_plugin_entry_fn)(void);

#define SG_PLUGIN_ENTRY_SYMBOL "sg_plugin_entry"

#ifdef __cplusplus
}
#endif

#endif /* SG_PLUGIN_H */
