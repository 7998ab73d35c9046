// The cell-config loader: TOML in, a CellConfig or one error naming the file,
// the line, the field and what was expected. Start-up only.

#include "sg/cell_config.hpp"

#include <numbers>

#include "sg/config/toml_reader.hpp"
#include "sg/number_text.hpp"

namespace sg {

std::string SourcePos::str() const {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

const TypeConfig* CellConfig::find_type(std::string_view type_name) const {
  for (const TypeConfig& t : types) {
    if (t.name == type_name) return &t;
  }
  return nullptr;
}

namespace {

using config::line_of;
using config::Range;
using config::TomlReader;

// A kStopAtFirst reader throws at its first error, so what it returns is
// there: `.value()` below never throws bad_optional_access. The loader's own
// checks stop it the same way, with fail().

SourcePos pos_of(const TomlReader& r, const toml::node& n) { return SourcePos{r.file().string(), line_of(n)}; }

// Every name and path of the cell config is a non-empty string.
std::string name(TomlReader& r, const toml::node& n, const std::string& field) {
  std::string s = r.string(n, field).value();
  if (s.empty()) r.fail(n, field, "expected a non-empty string");
  return s;
}

double number_in(TomlReader& r, const toml::node& n, const std::string& field, double lo, double hi,
                 std::string_view unit) {
  return r.number(n, field, Range::closed(lo, hi), unit).value();
}

constexpr double kDegree = std::numbers::pi / 180.0;

// An object's dimension: positive, and no larger than a robot cell could
// hold (a typo such as 50 for 0.05 would otherwise pass silently).
double length(TomlReader& r, const toml::node& n, const std::string& field) {
  constexpr double kMaxLength_m = 100.0;
  const double v = r.number(n, field, Range::above(0), "metres").value();
  if (v > kMaxLength_m) {
    r.fail(n, field, "expected at most " + number_text(kMaxLength_m) + " metres, got " + number_text(v) +
                          " (lengths are in metres: 5 cm is 0.05)");
  }
  return v;
}

std::uint32_t count(TomlReader& r, const toml::node& n, const std::string& field, double lo, double hi) {
  return static_cast<std::uint32_t>(r.integer(n, field, Range::closed(lo, hi)).value());
}

std::vector<std::string> names(TomlReader& r, const toml::node& n, const std::string& field) {
  std::vector<std::string> out;
  const toml::array& a = *r.array(n, field);
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(name(r, a[i], config::index_of(field, i)));
  return out;
}

// Relative paths start at the config file's directory.
std::filesystem::path relative_path(TomlReader& r, const toml::node& n, const std::string& field) {
  std::filesystem::path p = name(r, n, field);
  if (p.is_relative()) p = r.file().parent_path() / p;
  return p.lexically_normal();
}

void read_cell(TomlReader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "cell", {"name", "period_ms", "stale_after_ms", "retire_after_ms", "actions", "strict"});
  if (const auto* n = t.get("strict")) c.strict = r.boolean(*n, "cell.strict").value_or(false);
  if (const auto* n = t.get("name")) c.name = name(r, *n, "cell.name");
  if (const auto* n = t.get("actions")) {
    // Read by the tools that check conditions (sg check, sgd): the language
    // lives above the engine. Here only that the file is there.
    c.actions_file = relative_path(r, *n, "cell.actions");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(c.actions_file, ec)) {
      r.error(*n, "cell.actions",
              "cannot read " + c.actions_file.string() +
                  ": no such file (relative paths start at the config file's directory)");
    }
  }
  if (const auto* n = t.get("period_ms")) c.period_s = number_in(r, *n, "cell.period_ms", 0.01, 60000, "ms") / 1000.0;
  if (const auto* n = t.get("stale_after_ms")) {
    c.stale_after_s = number_in(r, *n, "cell.stale_after_ms", 1, 3.6e6, "ms") / 1000.0;
  }
  // An object whose pose comes every cycle must not be reported stale.
  if (c.stale_after_s <= c.period_s) {
    const toml::node* stale = t.get("stale_after_ms");
    const std::string field = stale != nullptr ? "cell.stale_after_ms" : "cell.period_ms";
    r.fail(stale != nullptr ? *stale : *t.get("period_ms"), field,
            "stale_after_ms " + number_text(c.stale_after_s * 1000.0) + " is not longer than period_ms " +
                number_text(c.period_s * 1000.0) +
                "; an object whose pose comes every cycle would be reported stale, so stale_after_ms must be > "
                "period_ms");
  }
  if (const auto* n = t.get("retire_after_ms")) {
    // 0: never. Otherwise it must outlast a cycle, as stale_after_ms must.
    c.retire_after_s = number_in(r, *n, "cell.retire_after_ms", 0, 8.64e7, "ms") / 1000.0;
    if (c.retire_after_s > 0 && c.retire_after_s <= c.period_s) {
      r.fail(*n, "cell.retire_after_ms",
             "retire_after_ms " + number_text(c.retire_after_s * 1000.0) + " is not longer than period_ms " +
                 number_text(c.period_s * 1000.0) +
                 "; an object whose pose comes every cycle would leave, so retire_after_ms must be 0 (never) or > "
                 "period_ms");
    }
  }
}

void read_change_detection(TomlReader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "change_detection", {"distance_m", "angle_deg"});
  if (const auto* n = t.get("distance_m")) {
    c.change_distance_m = number_in(r, *n, "change_detection.distance_m", 0, 1, "m");
  }
  if (const auto* n = t.get("angle_deg")) {
    c.change_angle_rad = number_in(r, *n, "change_detection.angle_deg", 0, 90, "degrees") * kDegree;
  }
}

void read_capacity(TomlReader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "capacity", {"objects", "triplets"});
  // Everything is allocated at start-up from these (the triplet pool, and in
  // sgd a change buffer of four events per triplet): the upper bounds keep a
  // typo from asking for gigabytes.
  if (const auto* n = t.get("objects")) c.max_objects = count(r, *n, "capacity.objects", 1, 100'000);
  if (const auto* n = t.get("triplets")) c.max_triplets = count(r, *n, "capacity.triplets", 1, 1'000'000);
}

void read_realtime(TomlReader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "realtime", {"policy", "priority", "cpu", "lock_memory"});
  if (const auto* n = t.get("policy")) {
    constexpr std::string_view kPolicies[] = {"off", "try", "require"};
    c.realtime.policy = r.choice(*n, "realtime.policy", "policy", kPolicies).value();
  }
  if (const auto* n = t.get("priority")) c.realtime.priority = static_cast<int>(count(r, *n, "realtime.priority", 1, 99));
  if (const auto* n = t.get("cpu")) {
    // -1, the default, leaves the thread wherever the scheduler puts it.
    const auto* i = n->as_integer();
    const std::int64_t cpu = i != nullptr ? i->get() : -2;
    if (cpu < -1 || cpu > 1023) {
      r.fail(*n, "realtime.cpu", "expected -1 (not pinned) or a CPU number in [0, 1023], got " +
                                     (i == nullptr ? config::type_name(*n) : std::to_string(cpu)));
    }
    c.realtime.cpu = static_cast<int>(cpu);
  }
  if (const auto* n = t.get("lock_memory")) c.realtime.lock_memory = r.boolean(*n, "realtime.lock_memory").value();
}

// { position_m = 0.003, rotation_deg = 1.5 }, or a [noise] table.
NoiseConfig read_noise(TomlReader& r, const toml::node& node, const std::string& where) {
  const toml::table& t = *r.table(node, where);
  r.check_keys(t, where, {"position_m", "rotation_deg"});
  NoiseConfig noise;
  noise.pos = pos_of(r, node);
  if (const auto* n = t.get("position_m")) noise.position_m = number_in(r, *n, where + ".position_m", 0, 1, "m");
  if (const auto* n = t.get("rotation_deg")) {
    noise.rotation_rad = number_in(r, *n, where + ".rotation_deg", 0, 90, "degrees") * kDegree;
  }
  return noise;
}

void read_filter(TomlReader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "filter", {"enabled", "min_cutoff_hz", "beta", "speed_cutoff_hz", "follow_sigma",
                             "outlier_gate_m", "outlier_gate_deg"});
  FilterConfig& f = c.filter;
  f.pos = pos_of(r, t);
  const Range positive = Range::above(0);
  if (const auto* n = t.get("enabled")) f.enabled = r.boolean(*n, "filter.enabled").value();
  if (const auto* n = t.get("min_cutoff_hz")) f.min_cutoff_hz = r.number(*n, "filter.min_cutoff_hz", positive, "Hz").value();
  if (const auto* n = t.get("beta")) f.beta = number_in(r, *n, "filter.beta", 0, 1000, "Hz per (sigma/s)");
  if (const auto* n = t.get("speed_cutoff_hz")) {
    f.speed_cutoff_hz = r.number(*n, "filter.speed_cutoff_hz", positive, "Hz").value();
  }
  if (const auto* n = t.get("follow_sigma")) f.follow_sigma = number_in(r, *n, "filter.follow_sigma", 0, 1000, "sigma");
  if (const auto* n = t.get("outlier_gate_m")) f.outlier_gate_m = number_in(r, *n, "filter.outlier_gate_m", 0, 100, "m");
  if (const auto* n = t.get("outlier_gate_deg")) {
    f.outlier_gate_rad = number_in(r, *n, "filter.outlier_gate_deg", 0, 180, "degrees") * kDegree;
  }
}

void read_segment(TomlReader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "segment", {"settle_ms", "flicker_ms"});
  SegmentConfig& s = c.segment;
  s.pos = pos_of(r, t);
  constexpr double kMaxMs = 3'600'000.0;  // an hour: beyond any pause within one demonstration
  if (const auto* n = t.get("settle_ms")) s.settle_s = number_in(r, *n, "segment.settle_ms", 1, kMaxMs, "ms") / 1000.0;
  if (const auto* n = t.get("flicker_ms")) s.flicker_s = number_in(r, *n, "segment.flicker_ms", 0, kMaxMs, "ms") / 1000.0;
}

void read_dwell(TomlReader& r, const toml::table& t, CellConfig& c) {
  DwellConfig& d = c.dwell;
  d.pos = pos_of(r, t);
  // A day is far beyond any cell's notion of "held for a moment": a typo.
  constexpr double kMaxDwell_ms = 86'400'000.0;
  for (const auto& [key, value] : t) {
    const std::string k(key.str());
    const double ms = number_in(r, value, "dwell." + k, 0, kMaxDwell_ms, "ms");
    if (k == "default_ms") {
      d.default_s = ms / 1000.0;
    } else {
      d.relations.push_back({k, ms / 1000.0, pos_of(r, value)});
    }
  }
}

constexpr std::string_view kShapes[] = {"box", "cube", "cylinder", "cone", "sphere", "gripper"};

// The keys and dimensions of each shape but the box.
void read_shape(TomlReader& r, const toml::table& t, const std::string& where, TypeConfig& type) {
  const std::string shape = r.choice(*r.required(t, where, "shape", "one of " + config::join(kShapes)),
                                     where + ".shape", "shape", kShapes)
                                .value();
  auto need = [&](std::string_view key) {
    return length(r, *r.required(t, where, key, "a " + shape + " needs it"), config::field_of(where, key));
  };
  if (shape == "box") {
    r.check_keys(t, where, {"shape", "size_m", "noise"});
    const std::string field = where + ".size_m";
    const toml::array& a = *r.array(*r.required(t, where, "size_m", "a box needs it"), field, 3,
                                    "[x, y, z], three edge lengths in metres");
    for (std::size_t i = 0; i < 3; ++i) type.dims[i] = length(r, a[i], config::index_of(field, i));
  } else if (shape == "cube") {
    r.check_keys(t, where, {"shape", "edge_m", "noise"});
    const double e = need("edge_m");
    type.dims = {e, e, e};
  } else if (shape == "cylinder" || shape == "cone") {
    r.check_keys(t, where, {"shape", "radius_m", "height_m", "noise"});
    type.shape = shape == "cone" ? SG_SHAPE_CONE : SG_SHAPE_CYLINDER;
    const double radius = need("radius_m");
    type.dims = {radius, need("height_m"), 0};
  } else if (shape == "sphere") {
    r.check_keys(t, where, {"shape", "radius_m", "noise"});
    type.shape = SG_SHAPE_SPHERE;
    type.dims = {need("radius_m"), 0, 0};
  } else {  // gripper
    r.check_keys(t, where, {"shape", "noise"});
    type.shape = SG_SHAPE_POINT;
    type.is_gripper = true;
  }
}

TypeConfig read_type(TomlReader& r, const std::string& type_name, const toml::node& node) {
  const std::string where = "types." + type_name;
  const toml::table& t = *r.table(node, where);
  if (type_name.empty()) r.fail(node, "types", "a type needs a name: [types.NAME], e.g. [types.cube]");
  TypeConfig type;
  type.name = type_name;
  type.pos = pos_of(r, node);
  if (const auto* n = t.get("noise")) type.noise = read_noise(r, *n, where + ".noise");
  type.shape = SG_SHAPE_BOX;
  read_shape(r, t, where, type);
  return type;
}

// `key = 0.01` or `key = { create = 0.01, destroy = 0.02 }`.
ParamConfig read_param(TomlReader& r, const std::string& key, const toml::node& value, const std::string& field) {
  ParamConfig param;
  param.key = key;
  param.pos = pos_of(r, value);
  const auto* pair = value.as_table();
  if (const auto* b = value.as_boolean()) {  // for a parameter of kind boolean; the model checks which
    param.create = param.destroy = b->get() ? 1.0 : 0.0;
    param.is_boolean = true;
    return param;
  }
  if (pair == nullptr) {
    param.create = param.destroy = r.number(value, field).value();
    return param;
  }
  r.check_keys(*pair, field, {"create", "destroy"});
  const toml::node* c = pair->get("create");
  const toml::node* d = pair->get("destroy");
  if (c == nullptr || d == nullptr) {
    r.fail(value, field, std::string("missing ") + (c == nullptr ? "create" : "destroy") +
                              ": a threshold table needs both, e.g. { create = 0.01, destroy = 0.02 }; "
                              "one plain number means no hysteresis");
  }
  param.create = r.number(*c, field + ".create").value();
  param.destroy = r.number(*d, field + ".destroy").value();
  param.has_pair = true;
  return param;
}

PluginConfig read_plugin(TomlReader& r, const toml::node& node, std::size_t index) {
  const std::string where = config::index_of("plugin", index);
  const toml::table& t = *r.table(node, where);
  PluginConfig p;
  const toml::node& plugin_name = *r.required(t, where, "name", "the plugin to load, e.g. \"on_top_of\"");
  p.name = name(r, plugin_name, where + ".name");
  p.pos = pos_of(r, plugin_name);  // errors about the plugin point at its name
  for (const auto& [key, value] : t) {
    const std::string k(key.str());
    const std::string field = "plugin '" + p.name + "'." + k;
    if (k == "name") continue;
    if (k == "library") {
      p.library = name(r, value, field);
    } else if (k == "path") {
      p.path = relative_path(r, value, field);
    } else {
      p.params.push_back(read_param(r, k, value, field));
    }
  }
  return p;
}

void read_attribute_table(TomlReader& r, const toml::node& node, CellConfig& c) {
  for (const auto& [type, list] : *r.table(node, "tables.attributes")) {
    const std::string field = "tables.attributes." + std::string(type.str());
    const toml::array& a = *r.array(list, field);
    for (std::size_t i = 0; i < a.size(); ++i) {
      c.admissible_attributes.push_back(
          {std::string(type.str()), name(r, a[i], config::index_of(field, i)), pos_of(r, a[i]), field});
    }
  }
}

void read_predicate_table(TomlReader& r, const toml::node& node, CellConfig& c) {
  const toml::array& a = *r.array(node, "tables.predicates");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string field = config::index_of("tables.predicates", i);
    const std::vector<std::string> row = names(r, a[i], field);
    if (row.size() != 3) {
      r.fail(a[i], field, "expected [subject_type, predicate, object_type], got " + std::to_string(row.size()) +
                               " names");
    }
    c.admissible_predicates.push_back({row[0], row[1], row[2], pos_of(r, a[i]), field});
  }
}

void read_exclusive_table(TomlReader& r, const toml::node& node, CellConfig& c) {
  const toml::array& a = *r.array(node, "tables.exclusive");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string field = config::index_of("tables.exclusive", i);
    std::vector<std::string> group = names(r, a[i], field);
    if (group.size() < 2) {
      r.fail(a[i], field, "expected a group of at least two attributes, got " + std::to_string(group.size()) +
                               "; a group of one excludes nothing");
    }
    c.exclusive_attributes.push_back({std::move(group), pos_of(r, a[i]), field});
  }
}

void read_tables(TomlReader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "tables", {"attributes", "predicates", "exclusive", "attributes_csv", "predicates_csv",
                             "exclusive_csv"});
  if (const auto* n = t.get("attributes")) read_attribute_table(r, *n, c);
  if (const auto* n = t.get("predicates")) read_predicate_table(r, *n, c);
  if (const auto* n = t.get("exclusive")) read_exclusive_table(r, *n, c);
  const std::pair<const char*, CsvTable> csvs[] = {{"attributes_csv", CsvTable::kAttributes},
                                                   {"predicates_csv", CsvTable::kPredicates},
                                                   {"exclusive_csv", CsvTable::kExclusive}};
  for (const auto& [key, kind] : csvs) {
    if (const auto* n = t.get(key)) {
      const std::string field = std::string("tables.") + key;
      const std::filesystem::path file = relative_path(r, *n, field);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(file, ec)) {
        r.fail(*n, field, "cannot read " + file.string() + ": no such file (relative paths start at the config file's directory)");
      }
      // Errors inside the table name the CSV file and its own line.
      Expected<Ok> imported = import_csv_table(file, kind, c);
      if (!imported) throw config::ReadError{imported.error().message};
    }
  }
}

void read_types(TomlReader& r, const toml::table& root, CellConfig& c) {
  const toml::node* types = root.get("types");
  if (types == nullptr) r.fail(0, "types", "missing: at least one [types.NAME] table");
  for (const auto& [type_name, node] : *r.table(*types, "types")) {
    c.types.push_back(read_type(r, std::string(type_name.str()), node));
  }
  if (c.types.empty()) r.fail(*types, "types", "no type declared: at least one [types.NAME] table is needed");
  if (c.types.size() > 65535) r.fail(*types, "types", "too many types");
}

void read_plugins(TomlReader& r, const toml::table& root, CellConfig& c) {
  if (const auto* n = root.get("plugins")) {
    const toml::table& t = *r.table(*n, "plugins");
    r.check_keys(t, "plugins", {"search_path"});
    if (const auto* sp = t.get("search_path")) {
      const toml::array& a = *r.array(*sp, "plugins.search_path");
      for (std::size_t i = 0; i < a.size(); ++i) {
        c.plugin_dirs.push_back(relative_path(r, a[i], config::index_of("plugins.search_path", i)));
      }
    }
  }
  if (const auto* n = root.get("plugin")) {
    const toml::array& a = *r.tables(*n, "plugin");
    for (std::size_t i = 0; i < a.size(); ++i) c.plugins.push_back(read_plugin(r, a[i], i));
  }
}

CellConfig read_config(TomlReader& r, const toml::table& root) {
  CellConfig c;
  c.source = r.file();
  r.check_keys(root, "", {"cell", "change_detection", "capacity", "realtime", "noise", "filter", "dwell", "segment",
                          "types", "plugins", "plugin", "tables"});
  if (const auto* n = root.get("cell")) read_cell(r, *r.table(*n, "cell"), c);
  if (const auto* n = root.get("change_detection")) {
    read_change_detection(r, *r.table(*n, "change_detection"), c);
  }
  if (const auto* n = root.get("capacity")) read_capacity(r, *r.table(*n, "capacity"), c);
  if (const auto* n = root.get("realtime")) read_realtime(r, *r.table(*n, "realtime"), c);
  if (const auto* n = root.get("noise")) c.noise = read_noise(r, *n, "noise");
  if (const auto* n = root.get("filter")) read_filter(r, *r.table(*n, "filter"), c);
  if (const auto* n = root.get("dwell")) read_dwell(r, *r.table(*n, "dwell"), c);
  if (const auto* n = root.get("segment")) read_segment(r, *r.table(*n, "segment"), c);
  read_types(r, root, c);
  read_plugins(r, root, c);
  if (const auto* n = root.get("tables")) read_tables(r, *r.table(*n, "tables"), c);
  return c;
}

}  // namespace

Expected<CellConfig> parse_cell_config(std::string_view text, const std::filesystem::path& source_name) {
  TomlReader reader(source_name, config::ErrorPolicy::kStopAtFirst);
  try {
    const std::optional<toml::table> root = reader.parse(text);
    return read_config(reader, root.value());
  } catch (const config::ReadError& e) {
    return Error{e.message};
  }
}

Expected<CellConfig> load_cell_config(const std::filesystem::path& file) {
  Expected<std::string> text = config::read_toml_file(file, "the cell config");
  if (!text) return text.error();
  return parse_cell_config(*text, file);
}

}  // namespace sg
