// The strict plugin loader, with fake plugins through the real loader
// (ros2_control's habit): each failure has its own reason and message, and a
// cell naming a bad plugin fails to build with the config line at fault.

#include <gtest/gtest.h>

#include <set>
#include <unistd.h>

#include <filesystem>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

const std::filesystem::path kFakes = SG_TEST_PLUGIN_DIR;

PluginFailure failure_of(const std::filesystem::path& file, std::string_view name) {
  auto loaded = load_plugin_library(file, name);
  EXPECT_TRUE(std::holds_alternative<PluginFailure>(loaded)) << file;
  return std::holds_alternative<PluginFailure>(loaded) ? std::get<PluginFailure>(loaded) : PluginFailure{};
}

TEST(PluginLoader, LoadsAGoodPlugin) {
  auto loaded = load_plugin_library(kFakes / "fake_good.so", "fake_good");
  ASSERT_TRUE(std::holds_alternative<LoadedPlugin>(loaded));
  const LoadedPlugin& sut = std::get<LoadedPlugin>(loaded);
  EXPECT_STREQ(sut.descriptor().name, "fake_good");
  EXPECT_EQ(sut.descriptor().abi_version, SG_PLUGIN_ABI_VERSION);
}

TEST(PluginLoader, EachFailureHasItsOwnReason) {
  struct Case {
    const char* file;
    const char* name;
    PluginLoadError reason;
    const char* says;
  } cases[] = {
      {"no_such_plugin.so", "no_such_plugin", PluginLoadError::kFileNotFound, "no such plugin file"},
      {"not_a_plugin.so", "not_a_plugin", PluginLoadError::kNotSharedObject, "cannot be loaded as a shared object"},
      {"fake_no_entry.so", "fake_no_entry", PluginLoadError::kSymbolMissing, "sg_plugin_entry"},
      {"fake_wrong_abi.so", "fake_wrong_abi", PluginLoadError::kAbiMismatch, "ABI version 1002"},
      {"fake_abi1.so", "fake_abi1", PluginLoadError::kAbiMismatch, "plugin ABI version 1, this sg needs version 2"},
      {"fake_small_struct.so", "fake_small_struct", PluginLoadError::kAbiMismatch,
       "descriptor of 8 bytes, this sg needs at least 88"},
      {"fake_null_evaluate.so", "fake_null_evaluate", PluginLoadError::kBadDescriptor, "evaluate function is missing"},
      {"fake_good.so", "someone_else", PluginLoadError::kBadDescriptor, "not 'someone_else'"},
  };
  for (const Case& c : cases) {
    const PluginFailure f = failure_of(kFakes / c.file, c.name);
    EXPECT_EQ(f.reason, c.reason) << c.file << ": " << f.message;
    EXPECT_NE(f.message.find(c.says), std::string::npos) << c.file << ": " << f.message;
    EXPECT_NE(f.message.find(c.file), std::string::npos) << "the message names the file: " << f.message;
  }
}

std::string cell_with_plugin(const std::string& plugin_entry) {
  return "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n\n[plugins]\nsearch_path = [\"" + kFakes.string() +
         "\"]\n\n[[plugin]]\n" + plugin_entry;
}

TEST(PluginLoader, ACellNamingABadPluginFailsAtItsLine) {
  struct Case {
    std::string entry;
    std::string says;
  } cases[] = {
      {"name = \"fake_wrong_abi\"\n", "plugin 'fake_wrong_abi': ABI mismatch"},
      {"name = \"fake_no_entry\"\n", "symbol missing"},
      {"name = \"not_a_plugin\"\n", "not a shared object"},
      {"name = \"fake_bad_params\"\n", "bad parameters: fake_bad_params rejects every configuration, by design"},
      {"name = \"nowhere\"\n", "file not found: no nowhere.so in the plugin search path"},
      {"name = \"fake_good\"\nlevel = { create = 3.0, destroy = 2.0 }\n", "create must be <= destroy"},
      {"name = \"fake_good\"\nlevel = 11.0\n", "outside [0, 10]"},
      {"name = \"fake_good\"\nlevle = 1.0\n", "unknown parameter (did you mean 'level'?)"},
      {"name = \"fake_good\"\npath = \"/nonexistent/fake_good.so\"\n", "file not found"},
  };
  for (const Case& c : cases) {
    const std::string text = cell_with_plugin(c.entry);
    Expected<CellModel> m = build_model(text);
    ASSERT_FALSE(m) << c.entry;
    EXPECT_NE(m.error().message.find(c.says), std::string::npos) << c.entry << " -> " << m.error().message;
    EXPECT_NE(m.error().message.find("test_cell.toml:"), std::string::npos) << m.error().message;
  }
}

TEST(PluginLoader, AGoodFakePluginWorksInACell) {
  Expected<CellModel> m = build_model(cell_with_plugin("name = \"fake_good\"\n") +
                                      "\n[tables.attributes]\ncube = [\"always\"]\n");
  ASSERT_TRUE(m) << m.error().message;
  SceneState state(*m);
  const PoseSample cube{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1};
  const StepResult r = step(state, PoseFrame{0, std::span(&cube, 1)});
  ASSERT_EQ(r.added.size(), 1u);
  EXPECT_EQ(m->relation(r.added[0].relation).name, "always");
}

// A plugin whose relations no admissible-table row names loads, creates and
// produces nothing: said at load with the plugin's line and the row to add;
// an error under [cell] strict = true.
TEST(PluginLoader, ARelationNoTableAdmitsIsWarnedAtLoad) {
  const std::string bare = cell_with_plugin("name = \"fake_good\"\n");
  Expected<CellModel> m = build_model(bare);
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->warnings().size(), 1u);
  const std::string& w = m->warnings().front();
  for (const char* says : {"test_cell.toml:", "plugin 'fake_good' decides 'always'", "no row of the admissible tables",
                           "never evaluated", "cube = [\"always\"] under [tables.attributes]"}) {
    EXPECT_NE(w.find(says), std::string::npos) << says << " in: " << w;
  }
  // A predicate's row is a triplet; the example names the cell's own type.
  Expected<CellModel> p = build_model(cell_with_plugin("name = \"fake_wrong_reach\"\n"));
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_EQ(p->warnings().size(), 1u);
  EXPECT_NE(p->warnings().front().find("[\"cube\", \"near_wrongly\", \"cube\"] to [tables] predicates"),
            std::string::npos)
      << p->warnings().front();
  // Admitted: no warning.
  Expected<CellModel> admitted = build_model(bare + "\n[tables.attributes]\ncube = [\"always\"]\n");
  ASSERT_TRUE(admitted) << admitted.error().message;
  EXPECT_TRUE(admitted->warnings().empty()) << admitted->warnings().front();
  // Strict: the same cell does not load, and says why.
  Expected<CellModel> strict = build_model("[cell]\nstrict = true\n\n" + bare);
  ASSERT_FALSE(strict);
  EXPECT_NE(strict.error().message.find("cell.strict = true: 1 warning is an error"), std::string::npos)
      << strict.error().message;
  EXPECT_NE(strict.error().message.find("plugin 'fake_good' decides 'always'"), std::string::npos)
      << strict.error().message;
}

// Two plugins in one shared object (sg_plugin_entries): each loaded by its
// name with the file as its library, each working in the cell.
TEST(PluginLoader, SeveralPluginsInOneFileLoadByNameWithTheirLibrary) {
  const std::string cell = "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n\n[plugins]\nsearch_path = [\"" +
                           kFakes.string() + "\"]\n\n" +
                           "[[plugin]]\nname = \"raised\"\nlibrary = \"fake_pair\"\nheight_mm = 50\n\n" +
                           "[[plugin]]\nname = \"level_with\"\nlibrary = \"fake_pair\"\n\n" +
                           "[tables.attributes]\ncube = [\"raised\"]\n\n[tables]\n" +
                           "predicates = [[\"cube\", \"level_with\", \"cube\"]]\n";
  Expected<CellModel> m = build_model(cell);
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->plugins().size(), 2u);
  EXPECT_EQ(m->plugins()[0].file(), m->plugins()[1].file()) << "one file";
  EXPECT_EQ(m->plugins()[0].file().filename(), "fake_pair.so");
  EXPECT_EQ(m->max_reach(), 0.1) << "level_with's reach_m";
  SceneState state(*m);
  const PoseSample cubes[] = {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1},
                              {"cube_2", "cube", {0.08, 0, 0.025}, {0, 0, 0, 1}, -1},
                              {"cube_3", "cube", {0.5, 0, 0.125}, {0, 0, 0, 1}, -1}};
  const StepResult r = step(state, PoseFrame{0, std::span(cubes)});
  std::set<std::string> facts;
  for (const Triplet& t : r.added) {
    facts.insert(std::string(state.object(t.subject).view.id) + " " + m->relation(t.relation).name + " " +
                 state.object(t.object).view.id);
  }
  EXPECT_EQ(facts, (std::set<std::string>{"cube_1 level_with cube_2", "cube_2 level_with cube_1",
                                          "cube_3 raised cube_3"}));

  // A name the file does not hold, and the file loaded by its own name.
  Expected<CellModel> wrong =
      build_model(cell_with_plugin("name = \"level\"\nlibrary = \"fake_pair\"\n"));
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("holds the plugins 'raised', 'level_with', none named 'level'"),
            std::string::npos)
      << wrong.error().message;
  const auto bare = load_plugin_library(kFakes / "fake_pair.so", "fake_pair");
  ASSERT_TRUE(std::holds_alternative<PluginFailure>(bare));
  EXPECT_EQ(std::get<PluginFailure>(bare).reason, PluginLoadError::kBadDescriptor);
  EXPECT_NE(std::get<PluginFailure>(bare).message.find("library = \"fake_pair\""), std::string::npos)
      << std::get<PluginFailure>(bare).message;
}

// Integer and boolean parameters: written as such in the config, checked
// by the host with the config's line, given to the plugin as numbers.
TEST(PluginLoader, IntegerAndBooleanParametersAreCheckedAtTheirLine) {
  auto raised = [](const std::string& params) {
    return cell_with_plugin("name = \"raised\"\nlibrary = \"fake_pair\"\n" + params) +
           "\n[tables.attributes]\ncube = [\"raised\"]\n";
  };
  struct Case {
    std::string params;
    std::string says;
  } bad[] = {
      {"height_mm = 2.5\n", "plugin 'raised'.height_mm: a whole number is expected"},
      {"height_mm = { create = 1, destroy = 2 }\n", "a plain whole number is expected"},
      {"height_mm = 20000\n", "outside [0, 10000]"},
      {"height_mm = true\n", "plugin 'raised'.height_mm: a number is expected"},
      {"enabled = 1\n", "plugin 'raised'.enabled: true or false is expected"},
      {"enabled = \"yes\"\n", "plugin 'raised'.enabled"},
  };
  for (const Case& c : bad) {
    Expected<CellModel> m = build_model(raised(c.params));
    ASSERT_FALSE(m) << c.params;
    EXPECT_NE(m.error().message.find(c.says), std::string::npos) << c.params << " -> " << m.error().message;
    EXPECT_NE(m.error().message.find("test_cell.toml:"), std::string::npos) << m.error().message;
  }
  const PoseSample up{"cube_1", "cube", {0, 0, 0.125}, {0, 0, 0, 1}, -1};  // lowest point at 0.1 m
  for (const auto& [params, holds] : std::vector<std::pair<std::string, bool>>{
           {"", true}, {"height_mm = 80\n", true}, {"height_mm = 120\n", false}, {"enabled = false\n", false}}) {
    Expected<CellModel> m = build_model(raised(params));
    ASSERT_TRUE(m) << params << m.error().message;
    SceneState state(*m);
    const StepResult r = step(state, PoseFrame{0, std::span(&up, 1)});
    EXPECT_EQ(r.added.size(), holds ? 1u : 0u) << params;
  }
}

TEST(PluginLoader, AnAbi1PluginIsRefusedWithHowToRebuildIt) {
  const PluginFailure f = failure_of(kFakes / "fake_abi1.so", "fake_abi1");
  EXPECT_EQ(f.reason, PluginLoadError::kAbiMismatch);
  // One sentence: the file, the version it has, how to rebuild it, where to read.
  for (const char* says : {"fake_abi1.so: plugin ABI version 1, this sg needs version 2",
                           "rebuild it against sg's plugin.h of ABI 2", "<sg/plugin_sdk.hpp>", "see docs/PLUGINS.md"}) {
    EXPECT_NE(f.message.find(says), std::string::npos) << says << " in: " << f.message;
  }
  EXPECT_EQ(f.message.find('\n'), std::string::npos) << f.message;
  EXPECT_EQ(f.message.find(". "), std::string::npos) << "one sentence: " << f.message;

  Expected<CellModel> m = build_model(cell_with_plugin("name = \"fake_abi1\"\n"));
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("test_cell.toml:"), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find("rebuild it against sg's plugin.h of ABI 2"), std::string::npos)
      << m.error().message;
}

TEST(PluginLoader, ADescriptorFromBeforeExplainLoadsWithoutOne) {
  // struct_size 88 (ABI 2 up to destroy): the loader copies those bytes
  // only, so the explain the fake put past them (a trap) reads as NULL.
  auto loaded = load_plugin_library(kFakes / "fake_before_explain.so", "fake_before_explain");
  ASSERT_TRUE(std::holds_alternative<LoadedPlugin>(loaded));
  const sg_plugin& d = std::get<LoadedPlugin>(loaded).descriptor();
  EXPECT_EQ(d.struct_size, SG_PLUGIN_MIN_STRUCT_SIZE);
  EXPECT_EQ(d.explain, nullptr);
  EXPECT_NE(d.evaluate, nullptr);
  EXPECT_NE(d.destroy, nullptr);
  // A descriptor of today's size keeps its explain.
  auto current = load_plugin_library(kFakes / "fake_explain_disagrees.so", "fake_explain_disagrees");
  ASSERT_TRUE(std::holds_alternative<LoadedPlugin>(current));
  EXPECT_NE(std::get<LoadedPlugin>(current).descriptor().explain, nullptr);
  // And a moved LoadedPlugin keeps its copy.
  LoadedPlugin moved = std::move(std::get<LoadedPlugin>(current));
  EXPECT_STREQ(moved.descriptor().name, "fake_explain_disagrees");
  EXPECT_NE(moved.descriptor().explain, nullptr);
}

TEST(PluginLoader, ReachAndDestroyAreOptional) {
  auto loaded = load_plugin_library(kFakes / "fake_minimal.so", "fake_minimal");
  ASSERT_TRUE(std::holds_alternative<LoadedPlugin>(loaded));
  EXPECT_EQ(std::get<LoadedPlugin>(loaded).descriptor().reach, nullptr);
  EXPECT_EQ(std::get<LoadedPlugin>(loaded).descriptor().destroy, nullptr);
  {
    // A predicate without reach reaches 0; its model builds, steps and goes
    // without a destroy to call.
    Expected<CellModel> m = build_model(cell_with_plugin("name = \"fake_minimal\"\n") +
                                        "\n[tables]\npredicates = [[\"cube\", \"never_near\", \"cube\"]]\n");
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->max_reach(), 0.0);
    SceneState state(*m);
    const PoseSample cubes[] = {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1},
                                {"cube_2", "cube", {0, 0, 0.075}, {0, 0, 0, 1}, -1}};
    const StepResult r = step(state, PoseFrame{0, std::span(cubes)});
    EXPECT_TRUE(r.added.empty());
    EXPECT_EQ(r.stats.plugin_errors, 0u);
  }
}

// ---- The directory rule (docs/PLUGINS.md "Where plugins load from") ----

// A scratch directory with a plugins/ directory in it, removed at the end.
class PluginDirs : public ::testing::Test {
 protected:
  void SetUp() override {
    namespace fs = std::filesystem;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() / ("sg_plugin_dirs_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "cell" / "plugins");
    fs::create_directories(root_ / "elsewhere");
    fs::permissions(root_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                               fs::perms::others_read | fs::perms::others_exec);
  }
  void TearDown() override { std::filesystem::remove_all(root_); }

  std::filesystem::path plugins() const { return root_ / "cell" / "plugins"; }
  // Builds a cell whose config lives in root/cell/cell.toml, with no default dirs.
  Expected<CellModel> build(const std::string& plugins_section, const std::string& plugin_entry) const {
    const std::string text = "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n\n" + plugins_section +
                             "\n[[plugin]]\n" + plugin_entry;
    Expected<CellConfig> config = parse_cell_config(text, root_ / "cell" / "cell.toml");
    if (!config) return config.error();
    return CellModel::build(*config, {});
  }
  void copy_good(const std::filesystem::path& to) const {
    std::filesystem::copy_file(kFakes / "fake_good.so", to, std::filesystem::copy_options::overwrite_existing);
  }

  std::filesystem::path root_;
};

TEST(PluginLoader, APluginNameIsAnIdentifier) {
  EXPECT_TRUE(is_plugin_name("on_top_of"));
  EXPECT_TRUE(is_plugin_name("Plugin2"));
  for (const char* bad : {"", "../fake_good", "sub/fake_good", "/tmp/fake_good", "fake.good", "fake-good", "a b"}) {
    EXPECT_FALSE(is_plugin_name(bad)) << bad;
  }
}

TEST(PluginLoader, ANameThatIsAPathIsRefusedAtItsLine) {
  for (const char* name : {"../test_plugins/fake_good", "/tmp/fake_good", "sub/fake_good", "..", "fake_good.so"}) {
    const std::string text = cell_with_plugin("name = \"" + std::string(name) + "\"\n");
    Expected<CellModel> m = build_model(text);
    ASSERT_FALSE(m) << name;
    EXPECT_NE(m.error().message.find("test_cell.toml:"), std::string::npos) << m.error().message;
    EXPECT_NE(m.error().message.find("bad name"), std::string::npos) << m.error().message;
    EXPECT_NE(m.error().message.find("is not a plugin name"), std::string::npos) << m.error().message;
  }
  const std::filesystem::path dirs[] = {kFakes};
  auto f = find_plugin_file("../test_plugins/fake_good", dirs);
  ASSERT_TRUE(std::holds_alternative<PluginFailure>(f));
  EXPECT_EQ(std::get<PluginFailure>(f).reason, PluginLoadError::kBadName);
}

TEST_F(PluginDirs, ARelativeSearchPathIsRelativeToTheConfigFile) {
  copy_good(plugins() / "fake_good.so");
  // The working directory is not the config's: only the config's directory can find it.
  Expected<CellModel> m = build("[plugins]\nsearch_path = [\"plugins\"]\n", "name = \"fake_good\"\n");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_TRUE(m->plugins()[0].file().is_absolute());
  EXPECT_EQ(m->plugins()[0].file(), std::filesystem::canonical(plugins() / "fake_good.so"));
}

TEST_F(PluginDirs, TheFileFoundIsAlwaysAbsoluteEvenFromARelativeDir) {
  copy_good(plugins() / "fake_good.so");
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(root_ / "cell");
  const std::filesystem::path dirs[] = {"plugins"};
  auto f = find_plugin_file("fake_good", dirs);
  std::filesystem::current_path(cwd);
  ASSERT_TRUE(std::holds_alternative<std::filesystem::path>(f)) << std::get<PluginFailure>(f).message;
  EXPECT_TRUE(std::get<std::filesystem::path>(f).is_absolute());
  EXPECT_EQ(std::get<std::filesystem::path>(f), std::filesystem::canonical(plugins() / "fake_good.so"));
}

TEST_F(PluginDirs, ASymlinkOutOfTheDirectoryIsRefused) {
  copy_good(root_ / "elsewhere" / "fake_good.so");
  std::filesystem::create_symlink(root_ / "elsewhere" / "fake_good.so", plugins() / "fake_good.so");
  Expected<CellModel> m = build("[plugins]\nsearch_path = [\"plugins\"]\n", "name = \"fake_good\"\n");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("cell.toml:"), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find("outside the plugin directories"), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find("elsewhere/fake_good.so"), std::string::npos) << m.error().message;
  const std::filesystem::path dirs[] = {plugins()};
  auto f = find_plugin_file("fake_good", dirs);
  ASSERT_TRUE(std::holds_alternative<PluginFailure>(f));
  EXPECT_EQ(std::get<PluginFailure>(f).reason, PluginLoadError::kOutsideDirectories);
}

TEST_F(PluginDirs, ARefusedEntryIsNotSkippedForOneFurtherDown) {
  // plugins/fake_good.so points out; the fakes' directory, searched next, has a
  // good one: the loader still refuses, it does not fall through.
  std::filesystem::create_symlink(kFakes / "fake_good.so", plugins() / "fake_good.so");
  Expected<CellModel> m = build("[plugins]\nsearch_path = [\"plugins\", \"" + kFakes.string() + "\"]\n",
                                "name = \"fake_good\"\n");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("outside the plugin directories"), std::string::npos) << m.error().message;
}

TEST_F(PluginDirs, ASymlinkInsideTheDirectoryIsAccepted) {
  copy_good(plugins() / "fake_good.so.1.0");
  std::filesystem::create_symlink("fake_good.so.1.0", plugins() / "fake_good.so");
  Expected<CellModel> m = build("[plugins]\nsearch_path = [\"plugins\"]\n", "name = \"fake_good\"\n");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->plugins()[0].file().filename(), "fake_good.so.1.0");
}

TEST_F(PluginDirs, ADanglingSymlinkIsNotFound) {
  std::filesystem::create_symlink(plugins() / "gone.so", plugins() / "fake_good.so");
  Expected<CellModel> m = build("[plugins]\nsearch_path = [\"plugins\"]\n", "name = \"fake_good\"\n");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("file not found"), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find("symlink to nothing"), std::string::npos) << m.error().message;
}

TEST_F(PluginDirs, AnExplicitPathMustBeAPluginInAConfiguredDirectory) {
  copy_good(plugins() / "fake_good.so");
  copy_good(root_ / "elsewhere" / "fake_good.so");
  const std::string section = "[plugins]\nsearch_path = [\"plugins\"]\n";
  Expected<CellModel> inside = build(section, "name = \"fake_good\"\npath = \"plugins/fake_good.so\"\n");
  EXPECT_TRUE(inside) << inside.error().message;
  Expected<CellModel> outside = build(section, "name = \"fake_good\"\npath = \"../elsewhere/fake_good.so\"\n");
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.error().message.find("cell.toml:"), std::string::npos) << outside.error().message;
  EXPECT_NE(outside.error().message.find("outside the plugin directories"), std::string::npos)
      << outside.error().message;
  copy_good(plugins() / "other.so");
  Expected<CellModel> renamed = build(section, "name = \"fake_good\"\npath = \"plugins/other.so\"\n");
  ASSERT_FALSE(renamed);
  EXPECT_NE(renamed.error().message.find("is not fake_good.so in a plugin directory"), std::string::npos)
      << renamed.error().message;
}

// An explicit path obeys the very rule a name does: what counts is the entry
// in the plugin directory, and a symlink there must stay there.
TEST_F(PluginDirs, AnExplicitPathFollowsTheSameSymlinkRuleAsAName) {
  const std::string section = "[plugins]\nsearch_path = [\"plugins\"]\n";
  copy_good(plugins() / "fake_good.so.1.0");
  std::filesystem::create_symlink("fake_good.so.1.0", plugins() / "fake_good.so");
  Expected<CellModel> versioned = build(section, "name = \"fake_good\"\npath = \"plugins/fake_good.so\"\n");
  ASSERT_TRUE(versioned) << versioned.error().message;
  EXPECT_EQ(versioned->plugins()[0].file().filename(), "fake_good.so.1.0");
  // A link outside the directories that points into one is still outside.
  std::filesystem::create_directories(root_ / "elsewhere");
  std::filesystem::create_symlink(plugins() / "fake_good.so.1.0", root_ / "elsewhere" / "fake_good.so");
  Expected<CellModel> linked = build(section, "name = \"fake_good\"\npath = \"../elsewhere/fake_good.so\"\n");
  ASSERT_FALSE(linked);
  EXPECT_NE(linked.error().message.find("outside the plugin directories"), std::string::npos)
      << linked.error().message;
  // And a link in the directory that points out is refused as by name.
  std::filesystem::remove(plugins() / "fake_good.so");
  std::filesystem::create_directories(root_ / "elsewhere" / "real");
  copy_good(root_ / "elsewhere" / "real" / "fake_good.so");
  std::filesystem::create_symlink(root_ / "elsewhere" / "real" / "fake_good.so", plugins() / "fake_good.so");
  Expected<CellModel> out = build(section, "name = \"fake_good\"\npath = \"plugins/fake_good.so\"\n");
  ASSERT_FALSE(out);
  EXPECT_NE(out.error().message.find("resolves to"), std::string::npos) << out.error().message;
}

TEST_F(PluginDirs, AWorldWritableFileIsRefused) {
  copy_good(plugins() / "fake_good.so");
  std::filesystem::permissions(plugins() / "fake_good.so", std::filesystem::perms::others_write,
                               std::filesystem::perm_options::add);
  const PluginFailure f = failure_of(plugins() / "fake_good.so", "fake_good");
  EXPECT_EQ(f.reason, PluginLoadError::kWorldWritable) << f.message;
  EXPECT_NE(f.message.find("the file is writable by every user"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("a cell runs as a service"), std::string::npos) << f.message;
  Expected<CellModel> m = build("[plugins]\nsearch_path = [\"plugins\"]\n", "name = \"fake_good\"\n");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("cell.toml:"), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find("plugin 'fake_good': world-writable"), std::string::npos) << m.error().message;
}

TEST_F(PluginDirs, AWorldWritableDirectoryIsRefused) {
  copy_good(plugins() / "fake_good.so");
  std::filesystem::permissions(plugins(), std::filesystem::perms::others_write, std::filesystem::perm_options::add);
  const PluginFailure f = failure_of(plugins() / "fake_good.so", "fake_good");
  EXPECT_EQ(f.reason, PluginLoadError::kWorldWritable) << f.message;
  EXPECT_NE(f.message.find("its directory"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("chmod o-w"), std::string::npos) << f.message;
}

}  // namespace
}  // namespace sg::test
