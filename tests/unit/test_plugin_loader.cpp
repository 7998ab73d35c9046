// The strict plugin loader, with fake plugins through the real loader
// (ros2_control's habit): each failure has its own reason and message, and a
// cell naming a bad plugin fails to build with the config line at fault.

#include <gtest/gtest.h>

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
      {"fake_wrong_abi.so", "fake_wrong_abi", PluginLoadError::kAbiMismatch, "ABI version 1001"},
      {"fake_small_struct.so", "fake_small_struct", PluginLoadError::kAbiMismatch, "descriptor of 8 bytes"},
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
  const StepResult r = step(*m, state, PoseFrame{0, std::span(&cube, 1)});
  ASSERT_EQ(r.added.size(), 1u);
  EXPECT_EQ(m->relation(r.added[0].relation).name, "always");
}

}  // namespace
}  // namespace sg::test
