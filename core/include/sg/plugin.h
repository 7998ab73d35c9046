/*
 * sg plugin ABI, version 2 — the C boundary between the engine and every
 * attribute, predicate and derived-attribute checker (docs/PLUGINS.md).
 *
 * A plugin is a shared object exporting exactly one symbol:
 *
 *     SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void);
 *
 * returning a pointer to a static, immutable descriptor (or, for several
 * plugins in one object, sg_plugin_entries: see the end of this file). The loader reads
 * `abi_version` (at offset 0 in every version of this ABI) and refuses any
 * other version, a plugin of ABI 1 with how to rebuild it; then `struct_size`
 * (at offset 4, at least SG_PLUGIN_MIN_STRUCT_SIZE); then every other field
 * the plugin's struct_size covers. Fields are only ever appended to
 * sg_plugin, and each appended one is optional: a plugin built against a
 * header before it (a smaller struct_size) has none, and loads as it did. No C++
 * exception may cross this boundary: every function returns a status
 * (negative = error). C++ plugins get that, and the boilerplate, from
 * <sg/plugin_sdk.hpp>.
 *
 * Phases:
 *   - create / destroy run at start-up and shut-down (NOT real-time): they may
 *     allocate and may fail.
 *   - evaluate runs on the cycle thread (REAL-TIME): no allocation, no lock,
 *     no system call, no I/O, bounded time. It must be deterministic: the same
 *     views give the same answer.
 *   - reach runs once after create (NOT real-time).
 *   - explain (optional) runs when a tool asks why a relation holds or not:
 *     REAL-TIME and re-entrant exactly as evaluate, and it answers as
 *     evaluate does for the same input (see sg_explanation).
 *
 * Threads: ONE instance serves every SceneState of a CellModel. A model is
 * built once and shared; each SceneState (sgd's cycle, sg eval, a test, a
 * benchmark thread) calls evaluate on the same instance, possibly at the same
 * time from several threads. So evaluate (and reach) get the instance as
 * `const void*`: they must only read it, keep no state between calls (no
 * cache, no counter, no scratch buffer in the instance) and be re-entrant.
 * What a call needs beyond the instance lives on its stack.
 *
 * Parameters are declared by the plugin (sg_param_spec) and validated by the
 * host's config loader (types, ranges, create/destroy order, unknown keys),
 * so that every plugin reports bad configuration the same way, with file and
 * line. The plugin receives resolved values in the order of its specs.
 *
 * Layout: every enum below is 4 bytes (checked at compile time; in C++ it has
 * the fixed underlying type shown, in C the compiler's int-sized enum, which
 * both GCC and Clang use unless -fshort-enums is given — which this header
 * refuses). Offsets noted as "LP64" are those of 64-bit Linux.
 */
#ifndef SG_PLUGIN_H
#define SG_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SG_PLUGIN_ABI_VERSION 2u

#if defined(__GNUC__)
#define SG_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define SG_PLUGIN_EXPORT
#endif

/* An enum of 4 bytes: in C++ with that fixed underlying type. */
#ifdef __cplusplus
#define SG_ENUM(name, type) enum name : type
#define SG_STATIC_ASSERT(cond, msg) static_assert(cond, msg)
#else
#define SG_ENUM(name, type) enum name
#define SG_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)
#endif

/* Status codes returned across the boundary (int32_t). */
#define SG_OK 0
#define SG_ERR_PARAM (-1) /* create: parameters rejected (message in err) */
#define SG_ERR_NOMEM (-2) /* create: allocation failed */
#define SG_ERR_STATE (-3) /* evaluate, a host service: the request makes no sense (a bug) */

/* evaluate's answer (non-negative values). */
#define SG_HOLDS 1
#define SG_DOES_NOT_HOLD 0

typedef SG_ENUM(sg_plugin_kind, uint32_t){
    SG_KIND_ATTRIBUTE = 1, /* (x, a, x) from x's own state                      */
    SG_KIND_PREDICATE = 2, /* (a, p, b) from the pair's geometry                */
    SG_KIND_DERIVED = 3    /* (x, a, x) from the relations present in the graph */
} sg_plugin_kind;

/* Which threshold applies: create (strict) or destroy (loose). */
typedef SG_ENUM(sg_mode, uint32_t){SG_MODE_CREATE = 0, SG_MODE_DESTROY = 1} sg_mode;

/* Shapes known to the host. Dimensions in sg_object_view.dims:
 *   BOX:      full edge lengths along body x, y, z
 *   CYLINDER: radius, height (axis body z), 0
 *   CONE:     base radius, height (axis body z, base at -h/2, apex at +h/2), 0
 *   SPHERE:   radius, 0, 0
 *   POINT:    a tool point (grippers): 0, 0, 0                                */
typedef SG_ENUM(sg_shape, uint32_t){
    SG_SHAPE_BOX = 1, SG_SHAPE_CYLINDER = 2, SG_SHAPE_CONE = 3, SG_SHAPE_SPHERE = 4, SG_SHAPE_POINT = 5,
} sg_shape;

/* Parameter kinds.
 *   UPPER: a threshold the measured value must stay at or below to hold
 *          (a distance, an angle): create <= destroy is required.
 *   LOWER: a threshold the measured value must reach to hold (an overlap
 *          fraction): create >= destroy is required.
 *   NUMBER: one plain number (create == destroy).
 *   INTEGER: one whole number in [min, max] (create == destroy; the config
 *          writes it without a fraction, the plugin gets it as a double).
 *   BOOLEAN: true or false in the config, 1.0 or 0.0 to the plugin
 *          (create == destroy; min 0, max 1).
 * A host older than a kind refuses a plugin that declares it ("unknown
 * kind"), so a plugin never runs on a parameter its host did not check.     */
typedef SG_ENUM(sg_param_kind, uint32_t){SG_PARAM_UPPER = 1, SG_PARAM_LOWER = 2, SG_PARAM_NUMBER = 3,
                                         SG_PARAM_INTEGER = 4, SG_PARAM_BOOLEAN = 5} sg_param_kind;

/* Roles for derived queries (sg_host.count_relations). */
typedef SG_ENUM(sg_role, uint32_t){SG_ROLE_SUBJECT = 0, SG_ROLE_OBJECT = 1} sg_role;

/* What sg_host.support_contact found (int32_t-sized). */
typedef SG_ENUM(sg_contact_status, int32_t){
    /* Both support surfaces exist, face each other, upper rests on lower: *out is filled. */
    SG_CONTACT_FOUND = 1,
    /* Both exist but do not face each other (no overlap in vertical
     * projection), or lower is the one on top: not in contact. */
    SG_CONTACT_NONE = 0,
    /* upper has no surface facing down, or lower none facing up, within
     * max_tilt_rad of the vertical (a tool point never has one; a box tilted
     * beyond it neither): the question does not apply to these poses. */
    SG_CONTACT_NOT_APPLICABLE = 2,
    /* A bad object index or a NULL out: a bug in the caller. */
    SG_CONTACT_ERROR = SG_ERR_STATE
} sg_contact_status;

SG_STATIC_ASSERT(sizeof(sg_plugin_kind) == 4 && sizeof(sg_mode) == 4 && sizeof(sg_shape) == 4 &&
                     sizeof(sg_param_kind) == 4 && sizeof(sg_role) == 4 && sizeof(sg_contact_status) == 4,
                 "sg plugin ABI: enums must be 4 bytes (do not build plugins with -fshort-enums)");

/* Two numberings of relations, never to be mixed:
 *   sg_relation_index  a relation's place in ITS PLUGIN's relations[]
 *                      (0..relation_count-1, descriptor order): what the
 *                      host passes to evaluate and reach.
 *   sg_relation_id     a relation's id in THE CELL, over every plugin's
 *                      relations: what sg_create_host.relation_id returns
 *                      and sg_host.count_relations takes. */
typedef uint32_t sg_relation_index;
typedef uint32_t sg_relation_id;
#define SG_NO_RELATION UINT32_MAX /* relation_id: the cell has no such relation */

/* LP64: name 0, kind 8, (4 bytes padding), default_create 16, default_destroy
 * 24, min 32, max 40, help 48; 56 bytes. */
typedef struct sg_param_spec {
  const char* name;      /* key in the plugin's config table, e.g. "distance_m" */
  sg_param_kind kind;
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

/* Read-only view of one object, valid for the duration of one evaluate call.
 * LP64: index 0, shape 4, id 8, type 16, dims 24, position 48, rotation 72,
 * is_gripper 144, closed 148; 152 bytes, no padding. */
typedef struct sg_object_view {
  uint32_t index;        /* host's object index, for host services              */
  sg_shape shape;
  const char* id;        /* "cube_1"                                            */
  const char* type;      /* "cube"                                              */
  double dims[3];        /* see sg_shape                                        */
  double position[3];    /* bounding-box centre (or tool point), world, metres  */
  double rotation[9];    /* body-to-world rotation, row-major; column k is body axis k */
  int32_t is_gripper;    /* 1 for objects of shape POINT carrying a flag        */
  int32_t closed;        /* gripper flag (0 for non-grippers)                   */
} sg_object_view;

/* Filled by sg_host.support_contact on SG_CONTACT_FOUND.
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

/* Services the host hands to evaluate. All are REAL-TIME safe, re-entrant,
 * and use the FCL objects the host keeps for the calling SceneState. */
typedef struct sg_host {
  void* ctx; /* the host's, opaque: pass it back, never read it */
  /* Distance in metres between the surfaces of objects a and b (0 when they
   * touch or overlap). Returns SG_OK or a negative status. */
  int32_t (*surface_distance)(void* ctx, uint32_t a, uint32_t b, double* out);
  /* Support contact of `upper` resting on `lower`: finds upper's bottom and
   * lower's top support surface (outward normal within max_tilt_rad of -z and
   * +z; for two curved surfaces, the normal where they meet too). See
   * sg_contact_status for the answers; *out is written only on
   * SG_CONTACT_FOUND. */
  sg_contact_status (*support_contact)(void* ctx, uint32_t upper, uint32_t lower, double max_tilt_rad,
                                       sg_support_contact* out);
  /* Derived plugins: the number of relational triplets of the cell relation
   * `relation_id` (from sg_create_host.relation_id) in which object x plays
   * `role`, as the graph stands now: the host evaluates derived attributes
   * after this cycle's pruning and creation. 0 for an unknown object or
   * relation (SG_NO_RELATION included). */
  uint32_t (*count_relations)(void* ctx, uint32_t x, sg_relation_id relation_id, sg_role role);
} sg_host;

/* What the host passes to create (NOT real-time), and only there. ctx is the
 * host's own, opaque to the plugin (the host defines struct
 * sg_create_context). */
typedef struct sg_create_context sg_create_context;
typedef struct sg_create_host {
  sg_create_context* ctx;
  /* The cell's id of a relation by name, or SG_NO_RELATION. Every plugin's
   * relations are registered before any plugin's create runs, so the answer
   * does not depend on the order of the plugins in the config. */
  sg_relation_id (*relation_id)(sg_create_context* ctx, const char* name);
} sg_create_host;

/* What a measure is in, for the host's wording (sg_measure.unit): metres
 * are written as mm, radians as degrees, fractions (0..1) as percent. */
typedef SG_ENUM(sg_unit, uint32_t){
    SG_UNIT_NONE = 0,     /* a plain number                                   */
    SG_UNIT_METRES = 1,
    SG_UNIT_RADIANS = 2,
    SG_UNIT_FRACTION = 3, /* 0..1                                             */
    SG_UNIT_COUNT = 4     /* a whole number of things (triplets, for derived) */
} sg_unit;

SG_STATIC_ASSERT(sizeof(sg_unit) == 4, "sg plugin ABI: enums must be 4 bytes");

#define SG_EXPLAIN_MAX_MEASURES 4u /* sg_explanation.measures            */
#define SG_EXPLAIN_TEXT_SIZE 128u  /* sg_explanation.text, with its NUL  */

/* One measured value against the threshold it is tested with.
 *   name       a static string ("gap", "overlap"): never NULL, never freed
 *   kind       UPPER: met when value <= threshold; LOWER: value >= threshold;
 *              NUMBER: value == threshold (as sg_param_kind)
 *   threshold  the value the relation is tested against in the explained
 *              mode (create or destroy), in the measure's unit
 *   met        1: this measure alone does not stop the relation; 0: it does.
 *              The plugin decides (a tolerance of its own may apply).
 * LP64: name 0, unit 8, kind 12, value 16, threshold 24, met 32, (4 bytes
 * padding); 40 bytes. */
typedef struct sg_measure {
  const char* name;
  sg_unit unit;
  sg_param_kind kind;
  double value;
  double threshold;
  int32_t met;
} sg_measure;

/* What explain fills: why the relation holds or not for this input, in
 * numbers and, for reasons that are no number ("gripper_1 is open"), in
 * words. explain writes measure_count, each measure it counts and text (at
 * least its NUL), whatever the buffer held before: the host need not clear
 * it.
 *   measure_count  0..SG_EXPLAIN_MAX_MEASURES
 *   text           NUL-terminated within SG_EXPLAIN_TEXT_SIZE bytes; "" when
 *                  the measures say it all. No unit conversion is expected of
 *                  the plugin: the host formats measures; text is free.
 * Rules (sg plugin-check checks them): SG_HOLDS only when every measure is
 * met; SG_DOES_NOT_HOLD with a reason: an unmet measure or a text.
 * LP64: measure_count 0, (4 bytes reserved), measures 8, text 168; 296
 * bytes. */
typedef struct sg_explanation {
  uint32_t measure_count;
  uint32_t reserved; /* 0 */
  sg_measure measures[SG_EXPLAIN_MAX_MEASURES];
  char text[SG_EXPLAIN_TEXT_SIZE];
} sg_explanation;

/* LP64: abi_version 0, struct_size 4, name 8, version 16, kind 24,
 * relation_count 28, relations 32, param_count 40, (4 bytes padding), params
 * 48, create 56, evaluate 64, reach 72, destroy 80, explain 88; 96 bytes.
 * A descriptor of 88 bytes (built before explain was appended) loads, with
 * no explain. */
typedef struct sg_plugin {
  uint32_t abi_version; /* SG_PLUGIN_ABI_VERSION; offset 0 in every version    */
  uint32_t struct_size; /* sizeof(sg_plugin) as the plugin was compiled        */
  const char* name;     /* must equal the name the config loads it by          */
  const char* version;  /* the plugin's own version, free text                 */
  sg_plugin_kind kind;
  uint32_t relation_count;
  const sg_relation_spec* relations; /* indexed by sg_relation_index           */
  uint32_t param_count;
  const sg_param_spec* params;

  /* Required. NOT real-time. values[i] belongs to params[i]. Stores the
   * instance (anything but NULL) in *instance. On failure write a sentence
   * into err (err_size bytes, NUL-terminated) and return a negative status. */
  int32_t (*create)(const sg_param_value* values, uint32_t value_count, const sg_create_host* host,
                    void** instance, char* err, size_t err_size);

  /* Required. REAL-TIME, re-entrant (see "Threads"). `relation_index`
   * indexes this plugin's relations[]. For attributes and derived attributes
   * `object` is NULL. Returns SG_HOLDS, SG_DOES_NOT_HOLD or a negative
   * status. */
  int32_t (*evaluate)(const void* instance, sg_relation_index relation_index, sg_mode mode,
                      const sg_object_view* subject, const sg_object_view* object, const sg_host* host);

  /* Optional (NULL: 0 for every relation). NOT real-time. Asked for
   * predicates only, once after create.
   * THE CONTRACT: evaluate may answer SG_HOLDS, in either mode, only for a
   * pair whose surfaces are at most reach(relation) apart (metres, as
   * sg_host.surface_distance measures). The host's broadphase pairs only
   * objects closer than the largest reach of the cell's admitted
   * predicates, so a pair that holds farther apart is asked only by chance:
   * its triplet appears late and vanishes early, with no error. Return the
   * largest distance at which the relation can still hold under its destroy
   * threshold: 0 only for relations of touching objects; a relation that
   * holds at any distance must bound it (a parameter), or it costs the
   * broadphase every pair. sg plugin-check tests this over generated
   * scenes and names the first pair that holds beyond its reach. */
  double (*reach)(const void* instance, sg_relation_index relation_index);

  /* Optional (NULL: nothing to free). NOT real-time. */
  void (*destroy)(void* instance);

  /* Optional (NULL, or not covered by struct_size: the plugin explains
   * nothing). Appended in ABI 2 without a version change: the host reads it
   * only when struct_size covers it. REAL-TIME and re-entrant, exactly as
   * evaluate (no allocation, lock, system call or I/O; the same input gives
   * the same answer and the same explanation), so that a tool may ask it
   * anywhere. The same arguments as evaluate, and `out`, which it fills
   * (sg_explanation). Returns what evaluate returns for the same input:
   * SG_HOLDS, SG_DOES_NOT_HOLD or a negative status (then *out means
   * nothing). The host asks in the mode that decides the triplet's next
   * change: SG_MODE_CREATE for an absent triplet (and for derived
   * attributes, which the engine asks in that mode), SG_MODE_DESTROY for a
   * present one. */
  int32_t (*explain)(const void* instance, sg_relation_index relation_index, sg_mode mode,
                     const sg_object_view* subject, const sg_object_view* object, const sg_host* host,
                     sg_explanation* out);
} sg_plugin;

/* The smallest descriptor the host accepts: ABI 2 as first released, up to
 * and including destroy (88 bytes on LP64). */
#define SG_PLUGIN_MIN_STRUCT_SIZE (offsetof(sg_plugin, destroy) + sizeof(void (*)(void*)))

SG_STATIC_ASSERT(offsetof(sg_plugin, abi_version) == 0 && offsetof(sg_plugin, struct_size) == 4,
                 "sg plugin ABI: abi_version and struct_size lead the descriptor in every version");

typedef const sg_plugin* (*sg_plugin_entry_fn)(void);

#define SG_PLUGIN_ENTRY_SYMBOL "sg_plugin_entry"

/* Several plugins in one shared object (a predicate and an attribute that
 * share their geometry, say): instead of sg_plugin_entry the object exports
 *
 *     SG_PLUGIN_EXPORT const sg_plugin* const* sg_plugin_entries(uint32_t* count);
 *
 * which stores the number of descriptors (1..SG_PLUGIN_MAX_ENTRIES) in *count
 * and returns a static array of that many pointers to static, immutable
 * descriptors, each checked as sg_plugin_entry's is, their names distinct. A
 * cell loads each by its own name, with the file's stem as `library`:
 *
 *     [[plugin]]
 *     name = "near_edge"
 *     library = "table_geometry"   # loads table_geometry.so
 *
 * An object exporting both symbols is refused (which one would be meant?).
 * A symbol added beside ABI 2, not a change of it: objects with
 * sg_plugin_entry load as before. */
typedef const sg_plugin* const* (*sg_plugin_entries_fn)(uint32_t* count);

#define SG_PLUGIN_ENTRIES_SYMBOL "sg_plugin_entries"
#define SG_PLUGIN_MAX_ENTRIES 64u

#ifdef __cplusplus
}
#endif

#endif /* SG_PLUGIN_H */
