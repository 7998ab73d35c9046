// The cell-config loader: TOML in, a CellConfig or one error naming the file,
// the line, the field and what was expected. Start-up only.

#include "sg/cell_config.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <toml++/toml.h>

#include "sg/number_text.hpp"
#include "sg/suggest.hpp"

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

// Thrown inside the loader only, caught at its boundary and turned into an Error.
struct ConfigError {
  std::string message;
};

class Reader {
 public:
  explicit Reader(std::filesystem::path source) : source_(std::move(source)) {}

  [[nodiscard]] SourcePos pos(const toml::node& n) const {
    return SourcePos{source_.string(), static_cast<std::uint32_t>(n.source().begin.line)};
  }

  [[noreturn]] void fail(const toml::node& n, const std::string& field, const std::string& what) const {
    throw ConfigError{pos(n).str() + ": " + field + ": " + what};
  }

  // Every key of `table` must be one of `known`.
  void check_keys(const toml::table& table, const std::string& where,
                  std::initializer_list<std::string_view> known) const {
    for (const auto& [key, value] : table) {
      bool found = false;
      for (const std::string_view k : known) found = found || k == key.str();
      if (!found) {
        std::string list;
        for (const std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(value, where + std::string(key.str()), "unknown key" + did_you_mean(key.str(), known) +
                                         "; expected one of: " + list);
      }
    }
  }

  double number(const toml::node& n, const std::string& field) const {
    double v = 0;
    if (const auto* f = n.as_floating_point()) {
      v = f->get();
    } else if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      fail(n, field, std::string("expected a number, got ") + type_name(n));
    }
    if (!std::isfinite(v)) fail(n, field, "expected a finite number, got " + std::to_string(v));
    return v;
  }

  double number_in(const toml::node& n, const std::string& field, double lo, double hi,
                   const char* unit) const {
    const double v = number(n, field);
    if (v < lo || v > hi) {
      fail(n, field, "expected a value in [" + number_text(lo) + ", " + number_text(hi) + "] " + unit + ", got " +
                         number_text(v));
    }
    return v;
  }

  double positive(const toml::node& n, const std::string& field, const char* unit) const {
    const double v = number(n, field);
    if (!(v > 0)) fail(n, field, std::string("expected a positive number of ") + unit + ", got " + number_text(v));
    return v;
  }

  // An object's dimension: positive, and no larger than a robot cell could
  // hold (a typo such as 50 for 0.05 would otherwise pass silently).
  double length(const toml::node& n, const std::string& field) const {
    const double v = positive(n, field, "metres");
    if (v > kMaxLength_m) {
      fail(n, field, "expected at most " + number_text(kMaxLength_m) + " metres, got " + number_text(v) +
                         " (lengths are in metres: 5 cm is 0.05)");
    }
    return v;
  }

  static constexpr double kMaxLength_m = 100.0;

  std::uint32_t count(const toml::node& n, const std::string& field, std::int64_t lo,
                      std::int64_t hi) const {
    const auto* i = n.as_integer();
    if (i == nullptr) fail(n, field, std::string("expected a whole number, got ") + type_name(n));
    const std::int64_t v = i->get();
    if (v < lo || v > hi) {
      fail(n, field, "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                         "], got " + std::to_string(v));
    }
    return static_cast<std::uint32_t>(v);
  }

  std::string string(const toml::node& n, const std::string& field) const {
    const auto* s = n.as_string();
    if (s == nullptr) fail(n, field, std::string("expected a string, got ") + type_name(n));
    if (s->get().empty()) fail(n, field, "expected a non-empty string");
    return s->get();
  }

  const toml::table& table(const toml::node& n, const std::string& field) const {
    const auto* t = n.as_table();
    if (t == nullptr) fail(n, field, std::string("expected a table, got ") + type_name(n));
    return *t;
  }

  const toml::array& array(const toml::node& n, const std::string& field) const {
    const auto* a = n.as_array();
    if (a == nullptr) fail(n, field, std::string("expected an array, got ") + type_name(n));
    return *a;
  }

  std::vector<std::string> strings(const toml::node& n, const std::string& field) const {
    std::vector<std::string> out;
    const toml::array& a = array(n, field);
    for (std::size_t i = 0; i < a.size(); ++i) {
      out.push_back(string(a[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  std::filesystem::path relative_path(const toml::node& n, const std::string& field) const {
    std::filesystem::path p = string(n, field);
    if (p.is_relative()) p = source_.parent_path() / p;
    return p.lexically_normal();
  }

  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table: return "a table";
      case toml::node_type::array: return "an array";
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      default: return "a date or time";
    }
  }

  [[nodiscard]] const std::filesystem::path& source() const { return source_; }

 private:
  std::filesystem::path source_;
};

void read_cell(const Reader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "cell.", {"name", "period_ms", "stale_after_ms"});
  if (const auto* n = t.get("name")) c.name = r.string(*n, "cell.name");
  if (const auto* n = t.get("period_ms")) c.period_s = r.number_in(*n, "cell.period_ms", 0.01, 60000, "ms") / 1000.0;
  if (const auto* n = t.get("stale_after_ms")) {
    c.stale_after_s = r.number_in(*n, "cell.stale_after_ms", 1, 3.6e6, "ms") / 1000.0;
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
}

void read_change_detection(const Reader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "change_detection.", {"distance_m", "angle_deg"});
  if (const auto* n = t.get("distance_m")) {
    c.change_distance_m = r.number_in(*n, "change_detection.distance_m", 0, 1, "m");
  }
  if (const auto* n = t.get("angle_deg")) {
    c.change_angle_rad = r.number_in(*n, "change_detection.angle_deg", 0, 90, "degrees") * std::numbers::pi / 180.0;
  }
}

void read_capacity(const Reader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "capacity.", {"objects", "triplets"});
  // Everything is allocated at start-up from these (the triplet pool, and in
  // sgd a change buffer of four events per triplet): the upper bounds keep a
  // typo from asking for gigabytes.
  if (const auto* n = t.get("objects")) c.max_objects = r.count(*n, "capacity.objects", 1, 100'000);
  if (const auto* n = t.get("triplets")) c.max_triplets = r.count(*n, "capacity.triplets", 1, 1'000'000);
}

void read_realtime(const Reader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "realtime.", {"policy", "priority", "cpu", "lock_memory"});
  if (const auto* n = t.get("policy")) {
    c.realtime.policy = r.string(*n, "realtime.policy");
    if (c.realtime.policy != "off" && c.realtime.policy != "try" && c.realtime.policy != "require") {
      r.fail(*n, "realtime.policy", "expected \"off\", \"try\" or \"require\", got \"" + c.realtime.policy + "\"" +
                                        did_you_mean(c.realtime.policy, {"off", "try", "require"}));
    }
  }
  if (const auto* n = t.get("priority")) c.realtime.priority = static_cast<int>(r.count(*n, "realtime.priority", 1, 99));
  if (const auto* n = t.get("cpu")) {
    // -1, the default, leaves the thread wherever the scheduler puts it.
    const auto* i = n->as_integer();
    if (i == nullptr || i->get() < -1 || i->get() > 1023) {
      r.fail(*n, "realtime.cpu", "expected -1 (not pinned) or a CPU number in [0, 1023], got " +
                                     (i == nullptr ? std::string(Reader::type_name(*n)) : std::to_string(i->get())));
    }
    c.realtime.cpu = static_cast<int>(i->get());
  }
  if (const auto* n = t.get("lock_memory")) {
    const auto* b = n->as_boolean();
    if (b == nullptr) {
      r.fail(*n, "realtime.lock_memory", std::string("expected true or false, got ") + Reader::type_name(*n));
    }
    c.realtime.lock_memory = b->get();
  }
}

// { position_m = 0.003, rotation_deg = 1.5 }, or a [noise] table.
NoiseConfig read_noise(const Reader& r, const toml::node& node, const std::string& where) {
  const toml::table& t = r.table(node, where);
  r.check_keys(t, where + ".", {"position_m", "rotation_deg"});
  NoiseConfig noise;
  noise.pos = r.pos(node);
  if (const auto* n = t.get("position_m")) noise.position_m = r.number_in(*n, where + ".position_m", 0, 1, "m");
  if (const auto* n = t.get("rotation_deg")) {
    noise.rotation_rad = r.number_in(*n, where + ".rotation_deg", 0, 90, "degrees") * std::numbers::pi / 180.0;
  }
  return noise;
}

void read_filter(const Reader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "filter.", {"enabled", "min_cutoff_hz", "beta", "speed_cutoff_hz", "follow_sigma",
                              "outlier_gate_m", "outlier_gate_deg"});
  FilterConfig& f = c.filter;
  f.pos = r.pos(t);
  if (const auto* n = t.get("enabled")) {
    const auto* b = n->as_boolean();
    if (b == nullptr) r.fail(*n, "filter.enabled", std::string("expected true or false, got ") + Reader::type_name(*n));
    f.enabled = b->get();
  }
  if (const auto* n = t.get("min_cutoff_hz")) f.min_cutoff_hz = r.positive(*n, "filter.min_cutoff_hz", "Hz");
  if (const auto* n = t.get("beta")) f.beta = r.number_in(*n, "filter.beta", 0, 1000, "Hz per (sigma/s)");
  if (const auto* n = t.get("speed_cutoff_hz")) f.speed_cutoff_hz = r.positive(*n, "filter.speed_cutoff_hz", "Hz");
  if (const auto* n = t.get("follow_sigma")) f.follow_sigma = r.number_in(*n, "filter.follow_sigma", 0, 1000, "sigma");
  if (const auto* n = t.get("outlier_gate_m")) f.outlier_gate_m = r.number_in(*n, "filter.outlier_gate_m", 0, 100, "m");
  if (const auto* n = t.get("outlier_gate_deg")) {
    f.outlier_gate_rad = r.number_in(*n, "filter.outlier_gate_deg", 0, 180, "degrees") * std::numbers::pi / 180.0;
  }
}

void read_dwell(const Reader& r, const toml::table& t, CellConfig& c) {
  DwellConfig& d = c.dwell;
  d.pos = r.pos(t);
  // A day is far beyond any cell's notion of "held for a moment": a typo.
  constexpr double kMaxDwell_ms = 86'400'000.0;
  for (const auto& [key, value] : t) {
    const std::string k(key.str());
    const double ms = r.number_in(value, "dwell." + k, 0, kMaxDwell_ms, "ms");
    if (k == "default_ms") {
      d.default_s = ms / 1000.0;
    } else {
      d.relations.push_back({k, ms / 1000.0, r.pos(value)});
    }
  }
}

TypeConfig read_type(const Reader& r, const std::string& name, const toml::node& node) {
  const std::string where = "types." + name;
  const toml::table& t = r.table(node, where);
  if (name.empty()) r.fail(node, "types", "a type needs a name: [types.NAME], e.g. [types.cube]");
  TypeConfig type;
  type.name = name;
  type.pos = r.pos(node);
  if (const auto* n = t.get("noise")) type.noise = read_noise(r, *n, where + ".noise");
  const toml::node* shape_node = t.get("shape");
  if (shape_node == nullptr) r.fail(node, where + ".shape", "missing: one of box, cube, cylinder, cone, sphere, gripper");
  const std::string shape = r.string(*shape_node, where + ".shape");
  auto need = [&](const char* key) -> const toml::node& {
    const toml::node* n = t.get(key);
    if (n == nullptr) r.fail(node, where + "." + key, "missing: a " + shape + " needs it");
    return *n;
  };
  if (shape == "box") {
    r.check_keys(t, where + ".", {"shape", "size_m", "noise"});
    const toml::node& n = need("size_m");
    const toml::array& a = r.array(n, where + ".size_m");
    if (a.size() != 3) {
      r.fail(n, where + ".size_m",
             "expected [x, y, z], three edge lengths in metres, got " + std::to_string(a.size()) + " values");
    }
    type.shape = SG_SHAPE_BOX;
    for (std::size_t i = 0; i < 3; ++i) type.dims[i] = r.length(a[i], where + ".size_m[" + std::to_string(i) + "]");
  } else if (shape == "cube") {
    r.check_keys(t, where + ".", {"shape", "edge_m", "noise"});
    const double e = r.length(need("edge_m"), where + ".edge_m");
    type.shape = SG_SHAPE_BOX;
    type.dims = {e, e, e};
  } else if (shape == "cylinder" || shape == "cone") {
    r.check_keys(t, where + ".", {"shape", "radius_m", "height_m", "noise"});
    type.shape = shape == "cone" ? SG_SHAPE_CONE : SG_SHAPE_CYLINDER;
    type.dims = {r.length(need("radius_m"), where + ".radius_m"), r.length(need("height_m"), where + ".height_m"), 0};
  } else if (shape == "sphere") {
    r.check_keys(t, where + ".", {"shape", "radius_m", "noise"});
    type.shape = SG_SHAPE_SPHERE;
    type.dims = {r.length(need("radius_m"), where + ".radius_m"), 0, 0};
  } else if (shape == "gripper") {
    r.check_keys(t, where + ".", {"shape", "noise"});
    type.shape = SG_SHAPE_POINT;
    type.is_gripper = true;
  } else {
    r.fail(*shape_node, where + ".shape",
           "unknown shape '" + shape + "'" +
               did_you_mean(shape, {"box", "cube", "cylinder", "cone", "sphere", "gripper"}) +
               "; expected one of: box, cube, cylinder, cone, sphere, gripper");
  }
  return type;
}

PluginConfig read_plugin(const Reader& r, const toml::node& node, std::size_t index) {
  const std::string where = "plugin[" + std::to_string(index) + "]";
  const toml::table& t = r.table(node, where);
  PluginConfig p;
  p.pos = r.pos(node);
  const toml::node* name = t.get("name");
  if (name == nullptr) r.fail(node, where + ".name", "missing: the plugin to load, e.g. \"on_top_of\"");
  p.name = r.string(*name, where + ".name");
  p.pos = r.pos(*name);  // errors about the plugin point at its name
  for (const auto& [key, value] : t) {
    const std::string k(key.str());
    const std::string field = "plugin '" + p.name + "'." + k;
    if (k == "name") continue;
    if (k == "path") {
      p.path = r.relative_path(value, field);
      continue;
    }
    ParamConfig param;
    param.key = k;
    param.pos = r.pos(value);
    if (const auto* pair = value.as_table()) {
      r.check_keys(*pair, field + ".", {"create", "destroy"});
      const toml::node* c = pair->get("create");
      const toml::node* d = pair->get("destroy");
      if (c == nullptr || d == nullptr) {
        r.fail(value, field, std::string("missing ") + (c == nullptr ? "create" : "destroy") +
                                 ": a threshold table needs both, e.g. { create = 0.01, destroy = 0.02 }; "
                                 "one plain number means no hysteresis");
      }
      param.create = r.number(*c, field + ".create");
      param.destroy = r.number(*d, field + ".destroy");
      param.has_pair = true;
    } else {
      param.create = param.destroy = r.number(value, field);
    }
    p.params.push_back(param);
  }
  return p;
}

void read_tables(const Reader& r, const toml::table& t, CellConfig& c) {
  r.check_keys(t, "tables.", {"attributes", "predicates", "exclusive", "attributes_csv", "predicates_csv",
                              "exclusive_csv"});
  if (const auto* n = t.get("attributes")) {
    const toml::table& attrs = r.table(*n, "tables.attributes");
    for (const auto& [type, list] : attrs) {
      const std::string field = "tables.attributes." + std::string(type.str());
      const toml::array& a = r.array(list, field);
      for (std::size_t i = 0; i < a.size(); ++i) {
        c.admissible_attributes.push_back(
            {std::string(type.str()), r.string(a[i], field + "[" + std::to_string(i) + "]"), r.pos(a[i]), field});
      }
    }
  }
  if (const auto* n = t.get("predicates")) {
    const toml::array& a = r.array(*n, "tables.predicates");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string field = "tables.predicates[" + std::to_string(i) + "]";
      const std::vector<std::string> row = r.strings(a[i], field);
      if (row.size() != 3) {
        r.fail(a[i], field,
               "expected [subject_type, predicate, object_type], got " + std::to_string(row.size()) + " names");
      }
      c.admissible_predicates.push_back({row[0], row[1], row[2], r.pos(a[i]), field});
    }
  }
  if (const auto* n = t.get("exclusive")) {
    const toml::array& a = r.array(*n, "tables.exclusive");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string field = "tables.exclusive[" + std::to_string(i) + "]";
      std::vector<std::string> group = r.strings(a[i], field);
      if (group.size() < 2) {
        r.fail(a[i], field, "expected a group of at least two attributes, got " + std::to_string(group.size()) +
                                "; a group of one excludes nothing");
      }
      c.exclusive_attributes.push_back({std::move(group), r.pos(a[i]), field});
    }
  }
  const std::pair<const char*, CsvTable> csvs[] = {{"attributes_csv", CsvTable::kAttributes},
                                                   {"predicates_csv", CsvTable::kPredicates},
                                                   {"exclusive_csv", CsvTable::kExclusive}};
  for (const auto& [key, kind] : csvs) {
    if (const auto* n = t.get(key)) {
      const std::string field = std::string("tables.") + key;
      const std::filesystem::path file = r.relative_path(*n, field);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(file, ec)) {
        r.fail(*n, field, "cannot read " + file.string() + ": no such file (relative paths start at the config file's directory)");
      }
      // Errors inside the table name the CSV file and its own line.
      Expected<Ok> imported = import_csv_table(file, kind, c);
      if (!imported) throw ConfigError{imported.error().message};
    }
  }
}

CellConfig read_config(const Reader& r, const toml::table& root) {
  CellConfig c;
  c.source = r.source();
  r.check_keys(root, "", {"cell", "change_detection", "capacity", "realtime", "noise", "filter", "dwell", "types",
                         "plugins", "plugin", "tables"});
  if (const auto* n = root.get("cell")) read_cell(r, r.table(*n, "cell"), c);
  if (const auto* n = root.get("change_detection")) {
    read_change_detection(r, r.table(*n, "change_detection"), c);
  }
  if (const auto* n = root.get("capacity")) read_capacity(r, r.table(*n, "capacity"), c);
  if (const auto* n = root.get("realtime")) read_realtime(r, r.table(*n, "realtime"), c);
  if (const auto* n = root.get("noise")) c.noise = read_noise(r, *n, "noise");
  if (const auto* n = root.get("filter")) read_filter(r, r.table(*n, "filter"), c);
  if (const auto* n = root.get("dwell")) read_dwell(r, r.table(*n, "dwell"), c);

  const toml::node* types = root.get("types");
  if (types == nullptr) throw ConfigError{r.source().string() + ": types: missing: at least one [types.NAME] table"};
  for (const auto& [name, node] : r.table(*types, "types")) {
    c.types.push_back(read_type(r, std::string(name.str()), node));
  }
  if (c.types.empty()) r.fail(*types, "types", "no type declared: at least one [types.NAME] table is needed");
  if (c.types.size() > 65535) r.fail(*types, "types", "too many types");

  if (const auto* n = root.get("plugins")) {
    const toml::table& t = r.table(*n, "plugins");
    r.check_keys(t, "plugins.", {"search_path"});
    if (const auto* sp = t.get("search_path")) {
      const toml::array& a = r.array(*sp, "plugins.search_path");
      for (std::size_t i = 0; i < a.size(); ++i) {
        c.plugin_dirs.push_back(r.relative_path(a[i], "plugins.search_path[" + std::to_string(i) + "]"));
      }
    }
  }
  if (const auto* n = root.get("plugin")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables()) r.fail(*n, "plugin", "expected [[plugin]] entries");
    for (std::size_t i = 0; i < a->size(); ++i) c.plugins.push_back(read_plugin(r, (*a)[i], i));
  }
  if (const auto* n = root.get("tables")) read_tables(r, r.table(*n, "tables"), c);
  return c;
}

}  // namespace

Expected<CellConfig> parse_cell_config(std::string_view text, const std::filesystem::path& source_name) {
  const Reader reader(source_name);
  try {
    const toml::table root = toml::parse(text, source_name.string());
    return read_config(reader, root);
  } catch (const toml::parse_error& e) {
    return Error{source_name.string() + ":" + std::to_string(e.source().begin.line) + ": " +
                 std::string(e.description())};
  } catch (const ConfigError& e) {
    return Error{e.message};
  }
}

Expected<CellConfig> load_cell_config(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string() + ": cannot read the cell config (does the file exist?)"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{file.string() + ": read error"};
  return parse_cell_config(text.str(), file);
}

}  // namespace sg
