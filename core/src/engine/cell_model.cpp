// CellModel::build — binds a CellConfig to plugins and resolves the tables.
// Start-up only.

#include "sg/cell_model.hpp"

#include "engine/low_pass.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "sg/number_text.hpp"
#include "sg/suggest.hpp"

namespace sg {

CellModel::~CellModel() = default;

std::optional<TypeId> CellModel::find_type(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < types_.size(); ++i) {
    if (types_[i].name == name) return TypeId(static_cast<TypeId::rep>(i));
  }
  return std::nullopt;
}

std::optional<RelationId> CellModel::find_relation(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < relations_.size(); ++i) {
    if (relations_[i].name == name) return RelationId(static_cast<RelationId::rep>(i));
  }
  return std::nullopt;
}

namespace {

struct BuildError {
  std::string message;
};

[[noreturn]] void fail(const SourcePos& pos, const std::string& what) { throw BuildError{pos.str() + ": " + what}; }

}  // namespace
}  // namespace sg

// What the host passes to create() (sg_create_host.ctx): the relations known
// so far, every plugin's registered before any create runs.
struct sg_create_context {
  const std::vector<sg::Relation>* relations;
};

namespace sg {
namespace {

sg_relation_id registry_relation_id(sg_create_context* ctx, const char* name) {
  if (ctx == nullptr || name == nullptr) return SG_NO_RELATION;
  for (std::size_t i = 0; i < ctx->relations->size(); ++i) {
    if ((*ctx->relations)[i].name == name) return static_cast<sg_relation_id>(i);
  }
  return SG_NO_RELATION;
}

// The directory rule (docs/PLUGINS.md "Where plugins load from"): by name
// from the directories, or an explicit `path =` that names such a file.
std::variant<std::filesystem::path, PluginFailure> locate_plugin(const PluginConfig& p,
                                                                 const std::vector<std::filesystem::path>& dirs) {
  if (!p.path.empty()) return check_plugin_path(p.path, library_of(p), dirs);
  return find_plugin_file(library_of(p), dirs);
}

std::vector<sg_param_value> resolve_params(const PluginConfig& p, const sg_plugin& d) {
  std::vector<sg_param_value> values(d.param_count);
  std::vector<bool> given(d.param_count, false);
  std::vector<std::string_view> names;
  for (std::uint32_t i = 0; i < d.param_count; ++i) names.emplace_back(d.params[i].name);
  for (const ParamConfig& c : p.params) {
    const auto it = std::find(names.begin(), names.end(), c.key);
    if (it == names.end()) {
      std::string list;
      for (const auto n : names) list += (list.empty() ? "" : ", ") + std::string(n);
      fail(c.pos, "plugin '" + p.name + "'." + c.key + ": unknown parameter" + did_you_mean(c.key, names) +
                      (list.empty() ? "; this plugin takes no parameters" : "; it takes: " + list));
    }
    const auto i = static_cast<std::size_t>(it - names.begin());
    const sg_param_spec& spec = d.params[i];
    const std::string field = "plugin '" + p.name + "'." + c.key;
    const std::string help = spec.help ? std::string(" (") + spec.help + ")" : std::string();
    if (spec.kind == SG_PARAM_BOOLEAN) {
      if (!c.is_boolean) fail(c.pos, field + ": true or false is expected" + help + ", not a number");
    } else if (c.is_boolean) {
      fail(c.pos, field + ": a number is expected" + help + ", not " + (c.create != 0 ? "true" : "false"));
    }
    if ((spec.kind == SG_PARAM_NUMBER || spec.kind == SG_PARAM_INTEGER) && c.has_pair) {
      fail(c.pos, field + ": a plain " + (spec.kind == SG_PARAM_INTEGER ? "whole number" : "number") +
                      " is expected" + help + ", not a create/destroy pair");
    }
    if (spec.kind == SG_PARAM_INTEGER && std::floor(c.create) != c.create) {
      fail(c.pos, field + ": a whole number is expected" + help + ", not " + number_text(c.create));
    }
    for (const double v : {c.create, c.destroy}) {
      if (v < spec.min || v > spec.max) {
        fail(c.pos, field + ": " + number_text(v) + " is outside [" + number_text(spec.min) + ", " + number_text(spec.max) + "]" +
                        (spec.help ? std::string(" (") + spec.help + ")" : ""));
      }
    }
    if (spec.kind == SG_PARAM_UPPER && c.create > c.destroy) {
      fail(c.pos, field + ": create " + number_text(c.create) + " is looser than destroy " + number_text(c.destroy) +
                      "; the value must stay at or below the threshold to hold, so create must be <= destroy");
    }
    if (spec.kind == SG_PARAM_LOWER && c.create < c.destroy) {
      fail(c.pos, field + ": create " + number_text(c.create) + " is looser than destroy " + number_text(c.destroy) +
                      "; the value must reach the threshold to hold, so create must be >= destroy");
    }
    values[i] = {c.create, c.destroy};
    given[i] = true;
  }
  for (std::uint32_t i = 0; i < d.param_count; ++i) {
    if (!given[i]) values[i] = {d.params[i].default_create, d.params[i].default_destroy};
  }
  return values;
}

}  // namespace

Expected<CellModel> CellModel::build(const CellConfig& config,
                                     std::span<const std::filesystem::path> default_plugin_dirs) {
  CellModel m;
  m.config_ = config;
  try {
    for (const TypeConfig& t : config.types) {
      const NoiseConfig& noise = t.noise ? *t.noise : config.noise;
      m.types_.push_back(ObjectType{t, noise.position_m, noise.rotation_rad});
    }
    // Every plugin's relations are registered before any create() runs, so
    // that create() can resolve any relation of the cell by name.
    m.load_plugins(default_plugin_dirs);
    m.create_plugins();
    m.take_reaches();
    m.warn_of_narrow_bands();
    m.resolve_tables();
    m.warn_of_unadmitted_relations();
    if (config.strict && !m.warnings_.empty()) {
      std::string all;
      for (const std::string& w : m.warnings_) all += "\n  " + w;
      return Error{config.source.string() + ": cell.strict = true: " + std::to_string(m.warnings_.size()) +
                   (m.warnings_.size() == 1 ? " warning is an error:" : " warnings are errors:") + all};
    }
  } catch (const BuildError& e) {
    return Error{e.message};
  }
  return m;
}

// Loads each plugin's library and registers its relations.
void CellModel::load_plugins(std::span<const std::filesystem::path> default_plugin_dirs) {
  const SourcePos file_pos{config_.source.string(), 0};
  std::vector<std::filesystem::path> dirs = config_.plugin_dirs;
  dirs.insert(dirs.end(), default_plugin_dirs.begin(), default_plugin_dirs.end());

  for (const PluginConfig& p : config_.plugins) {
    for (const LoadedPlugin& other : plugins_) {
      if (p.name == other.descriptor().name) fail(p.pos, "plugin '" + p.name + "' is loaded twice");
    }
    auto located = locate_plugin(p, dirs);
    if (auto* f = std::get_if<PluginFailure>(&located)) {
      fail(p.pos, "plugin '" + p.name + "': " + to_string(f->reason) + ": " + f->message);
    }
    const std::filesystem::path file = std::get<std::filesystem::path>(located);
    auto loaded = load_plugin_library(file, p.name);
    if (auto* f = std::get_if<PluginFailure>(&loaded)) {
      fail(p.pos, "plugin '" + p.name + "': " + to_string(f->reason) + ": " + f->message);
    }
    LoadedPlugin plugin = std::move(std::get<LoadedPlugin>(loaded));
    const sg_plugin& d = plugin.descriptor();
    for (std::uint32_t r = 0; r < d.relation_count; ++r) {
      const std::string name = d.relations[r].name;
      if (const auto existing = std::find_if(relations_.begin(), relations_.end(),
                                             [&](const Relation& x) { return x.name == name; });
          existing != relations_.end()) {
        fail(p.pos, "plugin '" + p.name + "' decides '" + name + "', which plugin '" +
                        plugins_[existing->plugin].descriptor().name + "' decides already");
      }
      relations_.push_back(Relation{name, static_cast<sg_plugin_kind>(d.kind),
                                      static_cast<std::uint32_t>(plugins_.size()), r, 0});
    }
    plugins_.push_back(std::move(plugin));
  }
  if (relations_.size() > kMaxRelations) {
    fail(file_pos, "the plugins decide " + std::to_string(relations_.size()) + " relations; at most " +
                       std::to_string(kMaxRelations) + " are supported");
  }
}

// Each plugin's create() with its resolved parameters.
void CellModel::create_plugins() {
  sg_create_context registry{&relations_};
  const sg_create_host host{&registry, registry_relation_id};
  for (std::size_t i = 0; i < plugins_.size(); ++i) {
    const PluginConfig& p = config_.plugins[i];
    LoadedPlugin& plugin = plugins_[i];
    const sg_plugin& d = plugin.descriptor();
    const std::vector<sg_param_value> values = resolve_params(p, d);
    void* instance = nullptr;
    char err[512] = {0};
    const int32_t status = d.create(values.data(), static_cast<uint32_t>(values.size()), &host, &instance,
                                    err, sizeof err);
    err[sizeof err - 1] = '\0';
    if (status < 0) {
      fail(p.pos, "plugin '" + p.name + "': " + to_string(PluginLoadError::kBadParameters) + ": " +
                      (err[0] ? err : "create() failed with status " + std::to_string(status)));
    }
    plugin.set_instance(instance);
  }
}

// The reach of every predicate: the broadphase margin.
void CellModel::take_reaches() {
  for (Relation& r : relations_) {
    if (r.kind != SG_KIND_PREDICATE) continue;
    const LoadedPlugin& plugin = plugins_[r.plugin];
    const sg_plugin& d = plugin.descriptor();
    r.reach = d.reach != nullptr ? d.reach(plugin.instance(), r.plugin_relation) : 0.0;  // NULL: reaches 0
    if (!std::isfinite(r.reach) || r.reach < 0) {
      fail(config_.plugins[r.plugin].pos, "plugin '" + r.name + "': reach() gave " + number_text(r.reach) +
                                             "; a finite distance >= 0 was expected");
    }
  }
}

// Bands too narrow for the declared noise. The rule: a threshold in
// metres (a key ending _m) measures a distance between two objects'
// poses, whose noise is sqrt(2) times one pose's sigma per axis, times
// the pose filter's noise gain at rest when the filter is on; one in
// degrees (_deg), an angle, the same with the rotation sigma. A band
// (destroy - create) under 3 sigma of that is crossed by noise alone
// often enough to see; the dwell does not enter the rule.
void CellModel::warn_of_narrow_bands() {
  double sigma_p = 0, sigma_r = 0;
  bool any_filtered = false;
  for (std::size_t t = 0; t < types_.size(); ++t) {
    sigma_p = std::max(sigma_p, types_[t].noise_position_m);
    sigma_r = std::max(sigma_r, types_[t].noise_rotation_rad);
    any_filtered = any_filtered || filtered(TypeId(static_cast<TypeId::rep>(t)));
  }
  const double gain = any_filtered ? filter_noise_gain(config_.filter, config_.period_s) : 1.0;
  for (const PluginConfig& p : config_.plugins) {
    for (const ParamConfig& param : p.params) {
      if (!param.has_pair) continue;
      const bool metres = param.key.ends_with("_m"), degrees = param.key.ends_with("_deg");
      const double sigma = metres ? sigma_p : degrees ? sigma_r * 180.0 / std::numbers::pi : 0.0;
      if (sigma <= 0) continue;
      const double band = std::abs(param.destroy - param.create);
      const double three_sigma = 3.0 * std::sqrt(2.0) * sigma * gain;
      if (band >= three_sigma) continue;
      const char* unit = metres ? " m" : " deg";
      warnings_.push_back(
          param.pos.str() + ": plugin '" + p.name + "'." + param.key + ": the hysteresis band " + number_text(band) + unit +
          " (create " + number_text(param.create) + ", destroy " + number_text(param.destroy) + ") is narrower than 3 sigma = " +
          number_text(three_sigma) + unit + " of " + (metres ? "a distance" : "an angle") +
          " between two poses with the declared noise (sigma " + number_text(sigma) + unit + " per axis, x sqrt(2)" +
          (any_filtered ? ", x " + number_text(gain) + " after the pose filter" : std::string(", no pose filter")) +
          "): noise alone will cross it; widen the band, filter, or give the relation a dwell");
    }
  }
}

// The admissible tables and the dwells, resolved to ids.
void CellModel::resolve_tables() {
  const std::size_t nt = types_.size();
  attributes_of_.assign(nt, {});
  derived_of_.assign(nt, {});
  predicates_of_.assign(nt * nt, {});
  exclusive_.assign(relations_.size(), 0);
  std::vector<std::string_view> type_names, relation_names;
  for (const auto& t : types_) type_names.emplace_back(t.name);
  for (const auto& r : relations_) relation_names.emplace_back(r.name);
  std::string relation_list;
  for (const auto n : relation_names) relation_list += (relation_list.empty() ? "" : ", ") + std::string(n);
  // "tables.predicates[2]: " — the key an entry was written under.
  auto at = [](const std::string& field) { return field.empty() ? std::string() : field + ": "; };
  auto type_of = [&](const std::string& name, const SourcePos& pos, const std::string& field) {
    const auto t = find_type(name);
    if (!t) {
      fail(pos, at(field) + "unknown type '" + name + "'" + did_you_mean(name, type_names) +
                    " (declare it as [types." + name + "])");
    }
    return *t;
  };
  auto relation_of = [&](const std::string& name, const SourcePos& pos, const std::string& field) {
    const auto r = find_relation(name);
    if (!r) {
      fail(pos, at(field) + "unknown relation '" + name + "'" + did_you_mean(name, relation_names) +
                    "; no loaded plugin decides it (they decide: " +
                    (relation_list.empty() ? std::string("nothing, no plugin is loaded") : relation_list) + ")");
    }
    return *r;
  };
  // Dwell (docs/SEMANTICS.md "Dwell"): the default for every relation the
  // plugins decide, a named one's own; derived attributes follow the
  // relations they rest on and have none.
  for (Relation& r : relations_) r.dwell_s = r.kind == SG_KIND_DERIVED ? 0.0 : config_.dwell.default_s;
  for (const DwellEntry& e : config_.dwell.relations) {
    const RelationId r = relation_of(e.relation, e.pos, "dwell." + e.relation);
    Relation& rel = relations_[r.value()];
    if (rel.kind == SG_KIND_DERIVED && e.seconds > 0) {
      fail(e.pos, "dwell." + e.relation + ": '" + e.relation +
                      "' is a derived attribute: it follows the relations it rests on, which have the dwell; "
                      "give it 0 or leave it out");
    }
    rel.dwell_s = e.seconds;
  }
  // A row written twice is a slip (a copy, or the same row inline and in a
  // CSV file): named with where it was first written.
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, SourcePos> seen;
  auto once = [&](std::uint32_t a, RelationId r, std::uint32_t b, const SourcePos& pos, const std::string& what) {
    const auto [it, inserted] = seen.emplace(std::tuple{a, static_cast<std::uint32_t>(r.value()), b}, pos);
    if (!inserted) fail(pos, what + " is listed twice (first at " + it->second.str() + ")");
  };
  for (const AttributeEntry& e : config_.admissible_attributes) {
    const TypeId t = type_of(e.type, e.pos, e.field);
    const RelationId r = relation_of(e.attribute, e.pos, e.field);
    const Relation& rel = relations_[r.value()];
    if (rel.kind == SG_KIND_PREDICATE) {
      fail(e.pos, at(e.field) + "'" + e.attribute + "' is a predicate, not an attribute: list it in tables.predicates");
    }
    once(t.value(), r, t.value(), e.pos, at(e.field) + "'" + e.attribute + "' for type '" + e.type + "'");
    auto& list = rel.kind == SG_KIND_DERIVED ? derived_of_[t.value()] : attributes_of_[t.value()];
    list.push_back(r);
  }
  for (const PredicateEntry& e : config_.admissible_predicates) {
    const TypeId s = type_of(e.subject_type, e.pos, e.field);
    const TypeId o = type_of(e.object_type, e.pos, e.field);
    const RelationId r = relation_of(e.predicate, e.pos, e.field);
    Relation& rel = relations_[r.value()];
    if (rel.kind != SG_KIND_PREDICATE) {
      fail(e.pos, at(e.field) + "'" + e.predicate + "' is an attribute, not a predicate: list it in tables.attributes");
    }
    once(s.value(), r, o.value(), e.pos,
         at(e.field) + "the triplet [" + e.subject_type + ", " + e.predicate + ", " + e.object_type + "]");
    predicates_of_[s.value() * nt + o.value()].push_back(r);
    max_reach_ = std::max(max_reach_, rel.reach);
  }
  std::vector<std::pair<std::vector<RelationId>, SourcePos>> groups;
  for (const ExclusiveGroup& g : config_.exclusive_attributes) {
    std::vector<RelationId> ids;
    for (const std::string& a : g.attributes) {
      const RelationId r = relation_of(a, g.pos, g.field);
      if (relations_[r.value()].kind == SG_KIND_PREDICATE) {
        fail(g.pos, at(g.field) + "'" + a + "' is a predicate; exclusive groups hold attributes only");
      }
      if (std::find(ids.begin(), ids.end(), r) != ids.end()) {
        fail(g.pos, at(g.field) + "'" + a + "' appears twice in the group; list each attribute once");
      }
      ids.push_back(r);
    }
    // An attribute may be in several groups (graspable excludes held, and
    // blocked); the same group twice is a slip.
    std::vector<RelationId> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [other, pos] : groups) {
      if (other == sorted) fail(g.pos, at(g.field) + "the same group is listed twice (first at " + pos.str() + ")");
    }
    groups.emplace_back(std::move(sorted), g.pos);
    for (const RelationId a : ids) {
      for (const RelationId b : ids) {
        if (a != b) exclusive_[a.value()] |= std::uint64_t{1} << b.value();
      }
    }
  }
  // Sorted by relation id: the output order of attributes is the plugin order.
  for (auto& v : attributes_of_) std::sort(v.begin(), v.end());
  for (auto& v : derived_of_) std::sort(v.begin(), v.end());
  for (auto& v : predicates_of_) std::sort(v.begin(), v.end());
}

// A relation that no row of the admissible tables names is never
// evaluated: its plugin loads and creates, and produces nothing. Said at
// load, with the row to add, in the cell's own type names.
void CellModel::warn_of_unadmitted_relations() {
  std::vector<bool> admitted(relations_.size(), false);
  for (const auto* lists : {&attributes_of_, &derived_of_, &predicates_of_}) {
    for (const std::vector<RelationId>& list : *lists) {
      for (const RelationId r : list) admitted[r.value()] = true;
    }
  }
  // A type to write the example row with: the first that is not a gripper.
  const auto object_type = std::find_if(types_.begin(), types_.end(), [](const ObjectType& t) { return !t.is_gripper; });
  const std::string example = object_type != types_.end() ? object_type->name
                              : types_.empty()            ? std::string("TYPE")
                                                          : types_.front().name;
  for (std::size_t i = 0; i < relations_.size(); ++i) {
    if (admitted[i]) continue;
    const Relation& r = relations_[i];
    const PluginConfig& p = config_.plugins[r.plugin];
    const std::string row = r.kind == SG_KIND_PREDICATE
                                ? "[\"" + example + "\", \"" + r.name + "\", \"" + example + "\"] to [tables] predicates"
                                : example + " = [\"" + r.name + "\"] under [tables.attributes]";
    warnings_.push_back(p.pos.str() + ": plugin '" + p.name + "' decides '" + r.name +
                        "', which no row of the admissible tables names: it is never evaluated and no triplet of it "
                        "appears; add a row such as " + row + " (with the types it applies to)");
  }
}

std::filesystem::path default_plugin_dir_for(const std::filesystem::path& exe) {
  return (exe.parent_path() / ".." / "lib" / "sg" / "plugins").lexically_normal();
}

Expected<CellModel> load_cell_model(const std::filesystem::path& config_file) {
  Expected<CellConfig> config = load_cell_config(config_file);
  if (!config) return config.error();
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::vector<std::filesystem::path> dirs;
  if (!ec) dirs.push_back(default_plugin_dir_for(exe));
  return CellModel::build(*config, dirs);
}

}  // namespace sg
