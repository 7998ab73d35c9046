// The cell configuration as written in TOML, checked for form but not yet
// bound to plugins (that is CellModel::build). Start-up only: allocates.
//
// The format is documented in docs/CONFIGURATION.md; config/thesis_cell.toml
// is the thesis's cell and the default of every tool.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sg/expected.hpp"
#include "sg/plugin.h"

namespace sg {

// Where a value was written, for error messages: "cell.toml:12".
struct SourcePos {
  std::string file;
  std::uint32_t line = 0;
  [[nodiscard]] std::string str() const;
};

// The measurement noise a pose source is expected to have (docs/SEMANTICS.md
// "Noise"): one standard deviation per axis. 0: not declared.
struct NoiseConfig {
  double position_m = 0;
  double rotation_rad = 0;
  SourcePos pos;  // where it was declared (line 0: not declared)
  [[nodiscard]] bool declared() const noexcept { return position_m > 0 || rotation_rad > 0; }
};

// An object type's name and geometry: the one shape type of the config
// (TypeConfig), the model (ObjectType) and sg-sim's planner.
struct ObjectShape {
  std::string name;
  sg_shape shape = SG_SHAPE_BOX;
  std::array<double, 3> dims{};  // as sg_object_view.dims (see sg/plugin.h)
  bool is_gripper = false;
};

struct TypeConfig : ObjectShape {
  std::optional<NoiseConfig> noise;  // this type's own; else the cell's [noise]
  SourcePos pos;
};

// One parameter as written: `distance_m = 0.01` or
// `distance_m = { create = 0.01, destroy = 0.02 }`.
struct ParamConfig {
  std::string key;
  double create = 0;
  double destroy = 0;
  bool has_pair = false;
  bool is_boolean = false;  // written true or false (create = destroy = 1 or 0)
  SourcePos pos;
};

struct PluginConfig {
  std::string name;                 // "on_top_of": the descriptor's name
  std::string library;              // the file stem ("" = name): several plugins may share one .so
  std::filesystem::path path;       // explicit file, empty = search plugin dirs
  std::vector<ParamConfig> params;
  SourcePos pos;
};

// Table entries keep where they were written (`pos`) and under which key
// (`field`: "tables.attributes.cube", "tables.predicates[2]",
// "tables.exclusive_csv"), for CellModel::build's messages.
struct AttributeEntry {
  std::string type;
  std::string attribute;
  SourcePos pos;
  std::string field;
};

struct PredicateEntry {
  std::string subject_type;
  std::string predicate;
  std::string object_type;
  SourcePos pos;
  std::string field;
};

struct ExclusiveGroup {
  std::vector<std::string> attributes;
  SourcePos pos;
  std::string field;
};

// [filter]: the per-object pose filter before change detection
// (docs/SEMANTICS.md "Pose filter"): a One Euro low-pass filter whose cutoff
// rises with speed, behind an outlier gate.
struct FilterConfig {
  bool enabled = true;             // takes effect only for types with declared noise
  double min_cutoff_hz = 1.0;      // the cutoff at rest
  double beta = 0.03;              // cutoff rise, Hz per (noise sigma per second) of speed
  double speed_cutoff_hz = 0.5;    // the low-pass of the speed estimate
  double follow_sigma = 6.0;       // a sample this many sigma from the estimate is followed at once (0: never)
  double outlier_gate_m = 0.03;    // a jump from the last accepted pose beyond this (or
  double outlier_gate_rad = 0.3490658503988659;  // this angle, 20 deg) is held back one sample
  SourcePos pos;
};

// [dwell]: time hysteresis (docs/SEMANTICS.md "Dwell"). A relation's test
// must pass (create) or fail (destroy) for its dwell before the triplet
// changes; 0 changes it in the cycle the test decides.
struct DwellEntry {
  std::string relation;
  double seconds = 0;
  SourcePos pos;
};
struct DwellConfig {
  double default_s = 0;             // every relation not named
  std::vector<DwellEntry> relations;
  SourcePos pos;
};

// [segment]: how a demonstration is cut into actions (docs/DEMONSTRATION.md).
struct SegmentConfig {
  double settle_s = 0.5;   // an action ends once the graph stayed unchanged this long
  double flicker_s = 0.1;  // a triplet's change undone within this is flicker, dropped
  SourcePos pos;
};

// [realtime]: what sgd (and sg-perf) ask for their cycle thread.
struct RealtimeConfig {
  std::string policy = "off";  // off | try | require
  int priority = 80;           // SCHED_FIFO, 1..99
  int cpu = -1;                // pin to this CPU; -1: leave it
  bool lock_memory = true;     // mlockall
};

struct CellConfig {
  std::filesystem::path source;        // the file it came from
  std::string name = "cell";
  double period_s = 0.01;              // cycle period
  double stale_after_s = 1.0;          // service: an object is stale past this without a pose
  double retire_after_s = 0.0;         // service: an object leaves past this without a pose (0: never)
  std::filesystem::path actions_file;  // [cell] actions: the cell's actions and watches (docs/CONDITIONS.md); "" none
  bool strict = false;                 // [cell] strict: the model's warnings at load are errors
  double change_distance_m = 0.001;    // change detection (thesis: rho-bar)
  double change_angle_rad = 0.0087266; // change detection (thesis: theta-bar), 0.5 deg
  std::uint32_t max_objects = 256;
  std::uint32_t max_triplets = 4096;
  RealtimeConfig realtime;
  NoiseConfig noise;
  FilterConfig filter;
  DwellConfig dwell;
  SegmentConfig segment;
  std::vector<TypeConfig> types;
  std::vector<std::filesystem::path> plugin_dirs;  // absolute, from [plugins].search_path
  std::vector<PluginConfig> plugins;
  std::vector<AttributeEntry> admissible_attributes;
  std::vector<PredicateEntry> admissible_predicates;
  std::vector<ExclusiveGroup> exclusive_attributes;

  [[nodiscard]] const TypeConfig* find_type(std::string_view name) const;
};

// The file stem a [[plugin]] entry loads: its library, or its name.
inline const std::string& library_of(const PluginConfig& p) noexcept { return p.library.empty() ? p.name : p.library; }

// Parses a cell config file. Errors name the file, the line, the field and
// what was expected.
Expected<CellConfig> load_cell_config(const std::filesystem::path& file);

// Same, from text (`source_name` is used in messages and to resolve relative
// paths such as CSV tables and plugin directories).
Expected<CellConfig> parse_cell_config(std::string_view text, const std::filesystem::path& source_name);

// The thesis's CSV form of the prior-knowledge tables, appended to `config`.
// Admissible attributes and predicates: `subject_type,relation,object_type`
// (attributes repeat the type); exclusive groups: `attr,attr[,attr...]`.
// Blank lines and lines starting with '#' are skipped. Errors name the CSV file
// and its own line: "tables/a.csv:3: tables.attributes_csv: ...".
enum class CsvTable { kAttributes, kPredicates, kExclusive };
Expected<Ok> import_csv_table(const std::filesystem::path& file, CsvTable table, CellConfig& config);

}  // namespace sg
