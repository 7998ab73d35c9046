// The strict plugin loader (docs/ARCHITECTURE.md "Plugin ABI"): one distinct error
// for each way a plugin can fail to load. Start-up only.

#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <iterator>
#include <optional>
#include <span>
#include <filesystem>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

#include "sg/cell_model.hpp"

namespace sg {

const char* to_string(PluginLoadError e) noexcept {
  switch (e) {
    case PluginLoadError::kFileNotFound: return "file not found";
    case PluginLoadError::kNotSharedObject: return "not a shared object";
    case PluginLoadError::kSymbolMissing: return "symbol missing";
    case PluginLoadError::kAbiMismatch: return "ABI mismatch";
    case PluginLoadError::kBadDescriptor: return "bad descriptor";
    case PluginLoadError::kBadParameters: return "bad parameters";
    case PluginLoadError::kBadName: return "bad name";
    case PluginLoadError::kOutsideDirectories: return "outside the plugin directories";
    case PluginLoadError::kWorldWritable: return "world-writable";
  }
  return "unknown";
}

LoadedPlugin::LoadedPlugin(void* library, const sg_plugin* descriptor, std::filesystem::path file)
    : library_(library), file_(std::move(file)) {
  // Only the bytes the plugin declared: its struct may end before the
  // fields appended since it was built.
  const std::size_t size = std::min<std::size_t>(descriptor->struct_size, sizeof(sg_plugin));
  std::memcpy(&descriptor_, descriptor, size);
}

LoadedPlugin::LoadedPlugin(LoadedPlugin&& other) noexcept
    : library_(other.library_),
      descriptor_(other.descriptor_),
      instance_(other.instance_),
      file_(std::move(other.file_)) {
  other.library_ = nullptr;
  other.descriptor_ = sg_plugin{};
  other.instance_ = nullptr;
}

LoadedPlugin& LoadedPlugin::operator=(LoadedPlugin&& other) noexcept {
  if (this != &other) {
    release();
    library_ = other.library_;
    descriptor_ = other.descriptor_;
    instance_ = other.instance_;
    file_ = std::move(other.file_);
    other.library_ = nullptr;
    other.descriptor_ = sg_plugin{};
    other.instance_ = nullptr;
  }
  return *this;
}

LoadedPlugin::~LoadedPlugin() { release(); }

void LoadedPlugin::release() noexcept {
  if (instance_ != nullptr && descriptor_.destroy != nullptr) descriptor_.destroy(instance_);
  instance_ = nullptr;
  if (library_ != nullptr) dlclose(library_);
  library_ = nullptr;
  descriptor_ = sg_plugin{};
}

namespace {

// What is wrong with a descriptor, or "" if nothing is.
std::string descriptor_problem(const sg_plugin& d, std::string_view expected_name) {
  if (d.name == nullptr || d.name[0] == '\0') return "the descriptor has no name";
  if (!expected_name.empty() && expected_name != d.name) {
    return "the descriptor is named '" + std::string(d.name) + "', not '" + std::string(expected_name) + "'";
  }
  if (d.kind != SG_KIND_ATTRIBUTE && d.kind != SG_KIND_PREDICATE && d.kind != SG_KIND_DERIVED) {
    return "unknown kind " + std::to_string(d.kind);
  }
  if (d.create == nullptr) return "the create function is missing";
  if (d.evaluate == nullptr) return "the evaluate function is missing";
  // reach and destroy are optional (sg/plugin.h): NULL reaches 0, frees nothing.
  if (d.relation_count == 0 || d.relations == nullptr) return "it decides no relation";
  for (std::uint32_t i = 0; i < d.relation_count; ++i) {
    if (d.relations[i].name == nullptr || d.relations[i].name[0] == '\0') {
      return "relation " + std::to_string(i) + " has no name";
    }
  }
  if (d.param_count > 0 && d.params == nullptr) return "it declares parameters but no table of them";
  for (std::uint32_t i = 0; i < d.param_count; ++i) {
    const sg_param_spec& p = d.params[i];
    const std::string which = "parameter " + std::to_string(i);
    if (p.name == nullptr || p.name[0] == '\0') return which + " has no name";
    if (p.kind != SG_PARAM_UPPER && p.kind != SG_PARAM_LOWER && p.kind != SG_PARAM_NUMBER &&
        p.kind != SG_PARAM_INTEGER && p.kind != SG_PARAM_BOOLEAN) {
      return which + " ('" + p.name + "') has an unknown kind " + std::to_string(static_cast<unsigned>(p.kind));
    }
    const bool single = p.kind == SG_PARAM_NUMBER || p.kind == SG_PARAM_INTEGER || p.kind == SG_PARAM_BOOLEAN;
    if (single && p.default_create != p.default_destroy) {
      return which + " ('" + p.name + "') is one value but has two defaults";
    }
    if (p.kind == SG_PARAM_INTEGER && std::floor(p.default_create) != p.default_create) {
      return which + " ('" + p.name + "') is a whole number but its default is not";
    }
    if (p.kind == SG_PARAM_BOOLEAN && (p.min != 0 || p.max != 1 || (p.default_create != 0 && p.default_create != 1))) {
      return which + " ('" + p.name + "') is a boolean: min 0, max 1, default 0 or 1";
    }
    const bool finite = std::isfinite(p.min) && std::isfinite(p.max) && std::isfinite(p.default_create) &&
                        std::isfinite(p.default_destroy);
    if (!finite || p.min > p.max || p.default_create < p.min || p.default_create > p.max ||
        p.default_destroy < p.min || p.default_destroy > p.max) {
      return which + " ('" + p.name + "') has defaults outside its own range";
    }
  }
  return {};
}

// One sentence: the file, the ABI it was built for, and how to rebuild it.
std::string abi_mismatch_message(const std::filesystem::path& file, std::uint32_t version) {
  const std::string head = file.string() + ": plugin ABI version " + std::to_string(version) +
                           ", this sg needs version " + std::to_string(SG_PLUGIN_ABI_VERSION);
  if (version == 1) {
    return head +
           ": rebuild it against sg's plugin.h of ABI 2: best on <sg/plugin_sdk.hpp> (a plugin class and "
           "SG_SDK_PLUGIN), or by hand with the typed enums, a const instance in evaluate and reach, "
           "sg_create_host in create and sg_contact_status from support_contact; see docs/PLUGINS.md "
           "\"From ABI 1 to ABI 2\"";
  }
  return head + " (rebuild the plugin against this sg's plugin.h; see docs/PLUGINS.md)";
}

// "" if neither `file` nor its directory may be written by every user; else why.
std::string world_writable_problem(const std::filesystem::path& file) {
  struct stat st {};
  for (const std::filesystem::path& p : {file, file.parent_path()}) {
    if (::stat(p.c_str(), &st) != 0) continue;  // vanished: dlopen will say so
    if ((st.st_mode & S_IWOTH) != 0) {
      char mode[8];
      (void)std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
      const bool is_dir = p != file;
      return (is_dir ? "its directory " + p.string() : std::string("the file")) + " is writable by every user (mode " +
             mode + "): a cell runs as a service and would run whatever anyone puts there; refused (chmod o-w " +
             p.string() + ")";
    }
  }
  return {};
}

// True if `file` is `dir` or lies under it (both canonical).
bool lies_under(const std::filesystem::path& file, const std::filesystem::path& dir) {
  auto f = file.begin();
  for (auto d = dir.begin(); d != dir.end(); ++d, ++f) {
    if (d->empty() && std::next(d) == dir.end()) break;  // a trailing '/'
    if (f == file.end() || *f != *d) return false;
  }
  return true;
}

}  // namespace

bool is_plugin_name(std::string_view name) noexcept {
  if (name.empty()) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

std::variant<std::filesystem::path, PluginFailure> find_plugin_file(
    std::string_view name, std::span<const std::filesystem::path> dirs) {
  namespace fs = std::filesystem;
  if (!is_plugin_name(name)) {
    return PluginFailure{PluginLoadError::kBadName,
                         "'" + std::string(name) +
                             "' is not a plugin name: a name is an identifier (letters, digits, '_'), never a "
                             "path; put the plugin's directory in [plugins] search_path and load it by name"};
  }
  const std::string file_name = std::string(name) + ".so";
  std::string searched;
  for (const fs::path& given : dirs) {
    std::error_code ec;
    const fs::path dir = fs::absolute(given, ec).lexically_normal();
    searched += (searched.empty() ? "" : ", ") + dir.string();
    if (ec) continue;
    const fs::path candidate = dir / file_name;
    const fs::file_status st = fs::symlink_status(candidate, ec);
    if (ec || !fs::exists(st)) continue;
    // The first directory with an entry of that name decides: a refused
    // entry is reported, never skipped for one further down the path.
    const fs::path canonical_dir = fs::canonical(dir, ec);
    if (ec) continue;
    const fs::path canonical_file = fs::canonical(candidate, ec);
    if (ec) {
      return PluginFailure{PluginLoadError::kFileNotFound,
                           candidate.string() + ": a symlink to nothing (" + ec.message() + ")"};
    }
    if (!lies_under(canonical_file, canonical_dir)) {
      return PluginFailure{PluginLoadError::kOutsideDirectories,
                           candidate.string() + " resolves to " + canonical_file.string() +
                               ", outside the plugin directory " + canonical_dir.string() +
                               "; plugins load only from the configured directories (copy the file there, or add "
                               "its own directory to [plugins] search_path)"};
    }
    return canonical_file;
  }
  return PluginFailure{PluginLoadError::kFileNotFound,
                       "no " + file_name + " in the plugin search path (" + searched + ")"};
}

std::variant<std::filesystem::path, PluginFailure> check_plugin_path(
    const std::filesystem::path& file, std::string_view name, std::span<const std::filesystem::path> dirs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    return PluginFailure{PluginLoadError::kFileNotFound, file.string() + ": no such plugin file"};
  }
  if (!is_plugin_name(name)) {
    return find_plugin_file(name, dirs);  // the same kBadName sentence
  }
  // The file must be <dir>/<name>.so for one of the directories; then the
  // directory rule itself decides (symlinks, canonical path), as for a name.
  const fs::path absolute = fs::absolute(file, ec).lexically_normal();
  if (!ec && absolute.filename() == std::string(name) + ".so") {
    for (const fs::path& given : dirs) {
      if (fs::equivalent(absolute.parent_path(), given, ec) && !ec) {
        const fs::path its_dir[] = {absolute.parent_path()};
        return find_plugin_file(name, its_dir);
      }
    }
  }
  std::string listed;
  for (const fs::path& d : dirs) listed += (listed.empty() ? "" : ", ") + d.string();
  return PluginFailure{PluginLoadError::kOutsideDirectories,
                       file.string() + " is not " + std::string(name) +
                           ".so in a plugin directory (" + listed +
                           "); plugins load only from the configured directories: add the file's directory to "
                           "[plugins] search_path and load the plugin by name"};
}

namespace {

// One descriptor's ABI: the version first, then the size, nothing else of
// the struct read before both are known to match. nullopt when they do.
std::optional<PluginFailure> abi_problem(const std::filesystem::path& file, const sg_plugin& d) {
  if (d.abi_version != SG_PLUGIN_ABI_VERSION) {
    return PluginFailure{PluginLoadError::kAbiMismatch, abi_mismatch_message(file, d.abi_version)};
  }
  // At least ABI 2 as first released; the fields appended since are
  // optional and read only as far as struct_size covers them.
  if (d.struct_size < SG_PLUGIN_MIN_STRUCT_SIZE) {
    return PluginFailure{PluginLoadError::kAbiMismatch,
                         file.string() + ": descriptor of " + std::to_string(d.struct_size) +
                             " bytes, this sg needs at least " + std::to_string(SG_PLUGIN_MIN_STRUCT_SIZE) +
                             " (rebuild the plugin against this sg's plugin.h)"};
  }
  return std::nullopt;
}

// descriptor_problem as a failure of `file`.
std::optional<PluginFailure> descriptor_failure(const std::filesystem::path& file, const sg_plugin& d,
                                                std::string_view expected_name) {
  std::string problem = descriptor_problem(d, expected_name);
  if (problem.empty()) return std::nullopt;
  return PluginFailure{PluginLoadError::kBadDescriptor, file.string() + ": " + problem};
}

// sg_plugin_entry's descriptor, checked.
std::variant<const sg_plugin*, PluginFailure> one_descriptor(const std::filesystem::path& file,
                                                             sg_plugin_entry_fn entry, std::string_view expected_name) {
  const sg_plugin* d = entry();
  if (d == nullptr) {
    return PluginFailure{PluginLoadError::kBadDescriptor, file.string() + ": " SG_PLUGIN_ENTRY_SYMBOL " returned NULL"};
  }
  if (std::optional<PluginFailure> f = abi_problem(file, *d)) return std::move(*f);
  if (std::optional<PluginFailure> f = descriptor_failure(file, *d, expected_name)) return std::move(*f);
  return d;
}

// Of sg_plugin_entries' descriptors, the one named `expected_name`; every
// one is checked for its ABI, and their names must be distinct.
std::variant<const sg_plugin*, PluginFailure> named_descriptor(const std::filesystem::path& file,
                                                               sg_plugin_entries_fn entries,
                                                               std::string_view expected_name) {
  std::uint32_t count = 0;
  const sg_plugin* const* list = entries(&count);
  if (list == nullptr || count == 0 || count > SG_PLUGIN_MAX_ENTRIES) {
    return PluginFailure{PluginLoadError::kBadDescriptor,
                         file.string() + ": " SG_PLUGIN_ENTRIES_SYMBOL " gave " +
                             (list == nullptr ? std::string("NULL") : std::to_string(count) + " descriptors") +
                             "; 1 to " + std::to_string(SG_PLUGIN_MAX_ENTRIES) + " are expected"};
  }
  std::vector<std::string> names;
  const sg_plugin* found = nullptr;
  for (std::uint32_t i = 0; i < count; ++i) {
    const sg_plugin* d = list[i];
    if (d == nullptr) {
      return PluginFailure{PluginLoadError::kBadDescriptor,
                           file.string() + ": " SG_PLUGIN_ENTRIES_SYMBOL "'s descriptor " + std::to_string(i) + " is NULL"};
    }
    if (std::optional<PluginFailure> f = abi_problem(file, *d)) return std::move(*f);
    const std::string name = d->name != nullptr ? d->name : "";
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      return PluginFailure{PluginLoadError::kBadDescriptor,
                           file.string() + ": two of its descriptors are named '" + name + "'"};
    }
    names.push_back(name);
    if (name == expected_name) found = d;
  }
  if (found == nullptr) {
    std::string list_text;
    for (const std::string& n : names) list_text += (list_text.empty() ? "'" : ", '") + n + "'";
    return PluginFailure{PluginLoadError::kBadDescriptor,
                         file.string() + ": holds the plugins " + list_text + ", none named '" +
                             std::string(expected_name) + "' (a [[plugin]] entry names one of them, with library = \"" +
                             file.stem().string() + "\")"};
  }
  if (std::optional<PluginFailure> f = descriptor_failure(file, *found, expected_name)) return std::move(*f);
  return found;
}

}  // namespace

std::variant<LoadedPlugin, PluginFailure> load_plugin_library(const std::filesystem::path& given,
                                                              std::string_view expected_name) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(given, ec)) {
    return PluginFailure{PluginLoadError::kFileNotFound, given.string() + ": no such plugin file"};
  }
  // Always an absolute path to dlopen: a name without '/' would be searched
  // in LD_LIBRARY_PATH and the system's directories.
  const std::filesystem::path file = std::filesystem::canonical(std::filesystem::absolute(given), ec);
  if (ec) return PluginFailure{PluginLoadError::kFileNotFound, given.string() + ": " + ec.message()};
  if (const std::string why = world_writable_problem(file); !why.empty()) {
    return PluginFailure{PluginLoadError::kWorldWritable, given.string() + ": " + why};
  }
  // RTLD_LOCAL: plugins do not see each other's symbols; RTLD_NOW: an
  // unresolved symbol fails here, not in the middle of a cycle.
  void* library = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library == nullptr) {
    const char* why = dlerror();
    return PluginFailure{PluginLoadError::kNotSharedObject,
                         file.string() + ": cannot be loaded as a shared object: " + (why ? why : "?")};
  }
  dlerror();
  void* single = dlsym(library, SG_PLUGIN_ENTRY_SYMBOL);
  void* several = dlsym(library, SG_PLUGIN_ENTRIES_SYMBOL);
  if (single == nullptr && several == nullptr) {
    dlclose(library);
    return PluginFailure{PluginLoadError::kSymbolMissing,
                         file.string() + ": exports no '" SG_PLUGIN_ENTRY_SYMBOL "' symbol (nor '" SG_PLUGIN_ENTRIES_SYMBOL
                                         "'; is it an sg plugin?)"};
  }
  if (single != nullptr && several != nullptr) {
    dlclose(library);
    return PluginFailure{PluginLoadError::kBadDescriptor,
                         file.string() + ": exports both '" SG_PLUGIN_ENTRY_SYMBOL "' and '" SG_PLUGIN_ENTRIES_SYMBOL
                                         "'; a plugin file exports one of them"};
  }
  std::variant<const sg_plugin*, PluginFailure> chosen =
      single != nullptr ? one_descriptor(file, reinterpret_cast<sg_plugin_entry_fn>(single), expected_name)
                        : named_descriptor(file, reinterpret_cast<sg_plugin_entries_fn>(several), expected_name);
  if (auto* f = std::get_if<PluginFailure>(&chosen)) {
    dlclose(library);
    return std::move(*f);
  }
  const sg_plugin* descriptor = std::get<const sg_plugin*>(chosen);
  return LoadedPlugin(library, descriptor, file);
}

}  // namespace sg
