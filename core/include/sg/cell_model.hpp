// CellModel: everything about a cell that does not change while it runs —
// types and their geometry, relations and the plugins that decide them, the
// prior-knowledge tables resolved to ids, thresholds and capacities.
// Built once at start-up (NOT real-time: loads plugins, allocates), then
// read-only and shared by every SceneState of the cell.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <variant>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sg/cell_config.hpp"
#include "sg/expected.hpp"
#include "sg/ids.hpp"
#include "sg/plugin.h"

namespace sg {

inline constexpr std::size_t kMaxRelations = 64;  // relation sets are 64-bit masks

struct ObjectType : ObjectShape {
  // The declared measurement noise of its poses (its own, or the cell's
  // [noise]), sigma per axis; 0: not declared, and its poses are not
  // filtered on that count.
  double noise_position_m = 0;
  double noise_rotation_rad = 0;
};

struct Relation {
  std::string name;
  sg_plugin_kind kind = SG_KIND_ATTRIBUTE;
  std::uint32_t plugin = 0;          // index into CellModel::plugins()
  std::uint32_t plugin_relation = 0; // index into that plugin's relations[]
  double reach = 0;                  // predicates: broadphase reach (m)
  double dwell_s = 0;                // time hysteresis ([dwell]); derived: always 0
};

// A loaded plugin: the library, its descriptor and its instance. Move-only;
// destroys the instance and closes the library when it goes. The descriptor
// is the host's copy of the first struct_size bytes of the plugin's (at most
// sizeof(sg_plugin)), the rest zero: a field appended after the plugin was
// built (explain) reads as NULL, never as memory past the plugin's struct.
class LoadedPlugin {
 public:
  LoadedPlugin() = default;
  LoadedPlugin(void* library, const sg_plugin* descriptor, std::filesystem::path file);
  LoadedPlugin(LoadedPlugin&& other) noexcept;
  LoadedPlugin& operator=(LoadedPlugin&& other) noexcept;
  LoadedPlugin(const LoadedPlugin&) = delete;
  LoadedPlugin& operator=(const LoadedPlugin&) = delete;
  ~LoadedPlugin();

  [[nodiscard]] const sg_plugin& descriptor() const noexcept { return descriptor_; }
  [[nodiscard]] void* instance() const noexcept { return instance_; }
  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }
  void set_instance(void* instance) noexcept { instance_ = instance; }

 private:
  void release() noexcept;
  void* library_ = nullptr;
  sg_plugin descriptor_{};
  void* instance_ = nullptr;
  std::filesystem::path file_;
};

// Why a plugin failed to load; each failure has its own message too.
enum class PluginLoadError {
  kFileNotFound,
  kNotSharedObject,
  kSymbolMissing,
  kAbiMismatch,
  kBadDescriptor,
  kBadParameters,
  kBadName,            // a [[plugin]] name that is not an identifier (a path, '..', empty)
  kOutsideDirectories, // the file (or a symlink's target) lies outside the plugin directories
  kWorldWritable,      // the file or its directory may be written by any user
};
const char* to_string(PluginLoadError e) noexcept;

struct PluginFailure {
  PluginLoadError reason;
  std::string message;
};

// Loads one plugin library and checks its descriptor (not its parameters).
// Exposed for tests and `sg plugin-check`; CellModel::build uses it.
// The file is resolved to its canonical absolute path and that is what is
// dlopen'ed (never a bare name: no LD_LIBRARY_PATH search); a file, or a
// directory holding it, that any user may write is refused (kWorldWritable).
std::variant<LoadedPlugin, PluginFailure> load_plugin_library(const std::filesystem::path& file,
                                                              std::string_view expected_name);

// A plugin name is an identifier: [A-Za-z0-9_]+ (no '/', no '.', not empty).
bool is_plugin_name(std::string_view name) noexcept;

// The directory rule (docs/PLUGINS.md "Where plugins load from"): the file of
// plugin `name` is <dir>/<name>.so for the first dir of `dirs` (made absolute)
// that has an entry of that name; its canonical path must lie under that
// dir's canonical path (a symlink out of the directory is refused). The
// answer is the canonical file. Failures: kBadName, kFileNotFound,
// kOutsideDirectories.
std::variant<std::filesystem::path, PluginFailure> find_plugin_file(
    std::string_view name, std::span<const std::filesystem::path> dirs);

// An explicit `path = ` of a [[plugin]] entry, checked against the same rule:
// the path as written must be <dir>/<name>.so for one of `dirs`, and that
// entry then passes find_plugin_file's rule (a symlink stays in its dir).
std::variant<std::filesystem::path, PluginFailure> check_plugin_path(
    const std::filesystem::path& file, std::string_view name, std::span<const std::filesystem::path> dirs);

class CellModel {
 public:
  // Loads the plugins the config names (searched in config.plugin_dirs, then
  // in `default_plugin_dirs`), validates their parameters and the tables.
  static Expected<CellModel> build(const CellConfig& config,
                                   std::span<const std::filesystem::path> default_plugin_dirs);

  CellModel(CellModel&&) noexcept = default;
  CellModel& operator=(CellModel&&) noexcept = default;
  CellModel(const CellModel&) = delete;
  CellModel& operator=(const CellModel&) = delete;
  ~CellModel();

  [[nodiscard]] const CellConfig& config() const noexcept { return config_; }
  [[nodiscard]] std::span<const ObjectType> types() const noexcept { return types_; }
  [[nodiscard]] std::span<const Relation> relations() const noexcept { return relations_; }
  [[nodiscard]] std::span<const LoadedPlugin> plugins() const noexcept { return plugins_; }
  [[nodiscard]] const ObjectType& type(TypeId t) const noexcept { return types_[t.value()]; }
  [[nodiscard]] const Relation& relation(RelationId r) const noexcept { return relations_[r.value()]; }

  // Lookups by name (start-up and tools; linear in the few types/relations).
  [[nodiscard]] std::optional<TypeId> find_type(std::string_view name) const noexcept;
  [[nodiscard]] std::optional<RelationId> find_relation(std::string_view name) const noexcept;

  // Prior knowledge, resolved. REAL-TIME safe (no allocation).
  [[nodiscard]] std::span<const RelationId> attributes_of(TypeId t) const noexcept {
    return attributes_of_[t.value()];
  }
  [[nodiscard]] std::span<const RelationId> derived_of(TypeId t) const noexcept {
    return derived_of_[t.value()];
  }
  [[nodiscard]] std::span<const RelationId> predicates_of(TypeId subject, TypeId object) const noexcept {
    return predicates_of_[subject.value() * types_.size() + object.value()];
  }
  // Bit r set: relation r is exclusive with `a` (never on one object together).
  [[nodiscard]] std::uint64_t exclusive_with(RelationId a) const noexcept {
    return exclusive_[a.value()];
  }
  // Whether a type's poses go through the pose filter (docs/SEMANTICS.md
  // "Pose filter"): [filter] enabled and noise declared for it.
  [[nodiscard]] bool filtered(TypeId t) const noexcept {
    const ObjectType& type = types_[t.value()];
    return config_.filter.enabled && (type.noise_position_m > 0 || type.noise_rotation_rad > 0);
  }
  // What the loader noticed but did not refuse, one sentence each with the
  // file and line: a hysteresis band too narrow for the declared noise
  // (docs/SEMANTICS.md "Noise and the pose filter"). Tools print them.
  [[nodiscard]] std::span<const std::string> warnings() const noexcept { return warnings_; }
  // Largest reach of any admissible predicate: the broadphase margin.
  [[nodiscard]] double max_reach() const noexcept { return max_reach_; }

 private:
  CellModel() = default;

  // build()'s phases, in order; each fails with the config's file:line.
  void load_plugins(std::span<const std::filesystem::path> default_plugin_dirs);
  void create_plugins();
  void take_reaches();
  void warn_of_narrow_bands();
  void resolve_tables();
  void warn_of_unadmitted_relations();

  CellConfig config_;
  std::vector<ObjectType> types_;
  std::vector<Relation> relations_;
  std::vector<LoadedPlugin> plugins_;
  std::vector<std::vector<RelationId>> attributes_of_;
  std::vector<std::vector<RelationId>> derived_of_;
  std::vector<std::vector<RelationId>> predicates_of_;
  std::vector<std::uint64_t> exclusive_;
  double max_reach_ = 0;
  std::vector<std::string> warnings_;
};

// The directory holding the built-in plugins for an executable at `exe`:
// `<exe dir>/../lib/sg/plugins`, as the build and the install lay it out.
std::filesystem::path default_plugin_dir_for(const std::filesystem::path& exe);

// Loads a config file and builds its model with the default plugin directory
// of the running executable. The one call every tool makes.
Expected<CellModel> load_cell_model(const std::filesystem::path& config_file);

}  // namespace sg
