// `sg plugin-check` as a plugin author runs it: the six built-in plugins
// pass every check, explain included; each fake bad plugin fails with its own
// reason (the loader's for a broken descriptor, the child's measurements for
// a broken evaluate or explain); a plugin without explain passes; a bad
// command line exits 2.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "process.hpp"

namespace sg::test {
namespace {

const std::filesystem::path kPlugins = SG_PLUGIN_DIR;
const std::filesystem::path kFakes = SG_TEST_PLUGIN_DIR;

struct Checked {
  int exit_code;
  nlohmann::json report;
  std::string err;
};

Checked check(const std::filesystem::path& plugin, const std::string& extra = "") {
  const ProcessResult r =
      run(bin("sg") + " plugin-check " + shell_quoted(plugin) + " --format json --calls 3000 " + extra);
  Checked c{r.exit_code, nlohmann::json::parse(r.out, nullptr, false), r.err};
  return c;
}

// The check named `name` in the report, or null.
nlohmann::json find_check(const nlohmann::json& report, const std::string& name) {
  if (!report.contains("checks")) return nullptr;
  for (const auto& c : report["checks"]) {
    if (c["name"] == name) return c;
  }
  return nullptr;
}

class BuiltInPlugin : public ::testing::TestWithParam<const char*> {};

TEST_P(BuiltInPlugin, PassesEveryCheck) {
  const Checked c = check(kPlugins / (std::string(GetParam()) + ".so"));
  ASSERT_FALSE(c.report.is_discarded()) << c.err;
  EXPECT_EQ(c.exit_code, 0) << c.report.dump(2);
  EXPECT_EQ(c.report["pass"], true);
  EXPECT_EQ(c.report["name"], GetParam());
  EXPECT_EQ(c.report["abi_version"], c.report["host_abi_version"]);
  EXPECT_GE(c.report["calls"].get<int>(), 3000);
  for (const char* name : {"load", "create", "crash", "allocations", "determinism", "errors", "explain", "time"}) {
    const auto k = find_check(c.report, name);
    ASSERT_FALSE(k.is_null()) << name;
    EXPECT_EQ(k["pass"], true) << k.dump();
  }
  EXPECT_EQ(find_check(c.report, "allocations")["allocating_calls"], 0);
  // Every built-in plugin explains, on every call evaluate got.
  EXPECT_EQ(c.report["explain"], true);
  const auto explain = find_check(c.report, "explain");
  EXPECT_EQ(explain["provided"], true);
  EXPECT_EQ(explain["calls"], c.report["calls"]);
  EXPECT_EQ(explain["allocating_calls"], 0);
  EXPECT_GT(find_check(c.report, "time")["max_us"].get<double>(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(PluginCheck, BuiltInPlugin,
                         ::testing::Values("on_top_of", "holding", "close_to", "orientation", "gripper_state",
                                           "derived"));

TEST(PluginCheck, ABuiltInPluginPassesInsideTheThesisCell) {
  const Checked c = check(kPlugins / "derived.so",
                          "--config " + shell_quoted(std::filesystem::path(SG_SOURCE_CONFIG_DIR) / "thesis_cell.toml"));
  EXPECT_EQ(c.exit_code, 0) << c.report.dump(2) << c.err;
}

TEST(PluginCheck, TheTextReportNamesEveryCheck) {
  const ProcessResult r = run(bin("sg") + " plugin-check " + shell_quoted(kPlugins / "on_top_of.so") + " --calls 1000");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* says : {"abi        version 2 (host 2)", "contact_gap_m (upper) create 0.005 destroy 0.01",
                           "PASS allocations: 0 per call", "PASS determinism", "PASS crash", "explain    provided",
                           "PASS explain: ", "p50", "max"}) {
    EXPECT_NE(r.out.find(says), std::string::npos) << says << "\n" << r.out;
  }
}

struct BadCase {
  const char* file;
  const char* check;   // the failing check
  const char* says;    // in its detail
};

std::string bad_case_name(const ::testing::TestParamInfo<BadCase>& param_info) {
  const std::string n = param_info.param.file;
  return n.substr(0, n.find('.'));
}

class BadPlugin : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadPlugin, FailsWithTheRightReason) {
  const BadCase& b = GetParam();
  const Checked c = check(kFakes / b.file);
  ASSERT_FALSE(c.report.is_discarded()) << c.err;
  EXPECT_EQ(c.exit_code, 1) << c.report.dump(2);
  EXPECT_EQ(c.report["pass"], false);
  const auto k = find_check(c.report, b.check);
  ASSERT_FALSE(k.is_null()) << c.report.dump(2);
  EXPECT_EQ(k["pass"], false) << k.dump();
  EXPECT_NE(k["detail"].get<std::string>().find(b.says), std::string::npos) << k.dump();
  // Only the one rule is broken: every other check that ran passed.
  for (const auto& other : c.report["checks"]) {
    if (other["name"] != b.check) {
      EXPECT_EQ(other["pass"], true) << other.dump();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    PluginCheck, BadPlugin,
    ::testing::Values(BadCase{"fake_wrong_abi.so", "load", "ABI mismatch: "},
                      BadCase{"fake_abi1.so", "load", "plugin ABI version 1, this sg needs version 2: rebuild it"},
                      BadCase{"fake_small_struct.so", "load", "descriptor of 8 bytes"},
                      BadCase{"fake_no_entry.so", "load", "symbol missing"},
                      BadCase{"fake_null_evaluate.so", "load", "evaluate function is missing"},
                      BadCase{"not_a_plugin.so", "load", "not a shared object"},
                      BadCase{"fake_bad_params.so", "create", "bad parameters: fake_bad_params rejects every"},
                      BadCase{"fake_allocates.so", "allocations", "calls allocated"},
                      BadCase{"fake_nondeterministic.so", "determinism", "answered differently the second time"},
                      BadCase{"fake_crashes.so", "crash", "signal 11"},
                      BadCase{"fake_evaluate_error.so", "errors", "negative status (-3 first)"},
                      BadCase{"fake_explain_disagrees.so", "explain",
                              "answered 0 (does not hold) where evaluate answered 1 (holds)"},
                      BadCase{"fake_explain_unterminated.so", "explain", "the text has no NUL in its 128 bytes"},
                      BadCase{"fake_explain_overflow.so", "explain",
                              "measure_count 5 is more than SG_EXPLAIN_MAX_MEASURES (4)"},
                      BadCase{"fake_wrong_reach.so", "reach", "holds at a surface distance of"}),
    bad_case_name);

// A file of several plugins: each is checked by --plugin NAME; without it the
// file's stem names none of them, which the load check says.
TEST(PluginCheck, EachPluginOfAFileOfSeveralIsCheckedByName) {
  for (const char* name : {"raised", "level_with"}) {
    const Checked c = check(kFakes / "fake_pair.so", std::string("--plugin ") + name);
    EXPECT_EQ(c.exit_code, 0) << name << ": " << c.report.dump(2) << c.err;
    EXPECT_EQ(c.report["name"], name);
  }
  const Checked level = check(kFakes / "fake_pair.so", "--plugin level_with");
  const auto reach = find_check(level.report, "reach");
  ASSERT_FALSE(reach.is_null()) << level.report.dump(2);
  EXPECT_GT(reach["holding_pairs"].get<int>(), 0) << "level pairs on the table, within 0.1 m";
  const Checked bare = check(kFakes / "fake_pair.so");
  EXPECT_EQ(bare.exit_code, 1);
  const auto load = find_check(bare.report, "load");
  ASSERT_FALSE(load.is_null()) << bare.report.dump(2);
  EXPECT_NE(load["detail"].get<std::string>().find("holds the plugins 'raised', 'level_with', none named 'fake_pair'"),
            std::string::npos)
      << load["detail"];
}

TEST(PluginCheck, ACrashIsReportedWithItsInput) {
  const Checked c = check(kFakes / "fake_crashes.so");
  const auto k = find_check(c.report, "crash");
  ASSERT_FALSE(k.is_null()) << c.report.dump(2);
  EXPECT_EQ(k["signal"], 11);
  EXPECT_EQ(k["input"]["scene_kind"], "upside_down");
  EXPECT_EQ(k["input"]["relation"], "crashes_on");
  EXPECT_LT(k["input"]["subject"]["body_z_in_world"][2].get<double>(), -0.99);  // what makes it crash
}

TEST(PluginCheck, AnErrorNamesTheShapeThatCausedIt) {
  const Checked c = check(kFakes / "fake_evaluate_error.so");
  EXPECT_EQ(find_check(c.report, "errors")["input"]["subject"]["type"], "sphere") << c.report.dump(2);
}

TEST(PluginCheck, BadParametersGetTheLoadersMessage) {
  const Checked c = check(kFakes / "fake_good.so", "--params '{ level = 11.0 }'");
  EXPECT_EQ(c.exit_code, 1);
  const auto k = find_check(c.report, "create");
  ASSERT_FALSE(k.is_null()) << c.report.dump(2);
  EXPECT_NE(k["detail"].get<std::string>().find("level: 11 is outside [0, 10]"), std::string::npos) << k.dump();
  const Checked ok = check(kFakes / "fake_good.so", "--params '{ level = { create = 3.0, destroy = 4.0 } }'");
  EXPECT_EQ(ok.exit_code, 0) << ok.report.dump(2);
}

TEST(PluginCheck, APluginWithoutReachOrDestroyPasses) {
  const Checked c = check(kFakes / "fake_minimal.so");
  EXPECT_EQ(c.exit_code, 0) << c.report.dump(2) << c.err;
}

TEST(PluginCheck, APluginWithoutExplainPassesAndSaysSo) {
  // fake_minimal's explain is NULL; fake_before_explain's descriptor ends
  // before the field (its explain, past struct_size, would trap if called).
  for (const char* file : {"fake_minimal.so", "fake_before_explain.so"}) {
    const Checked c = check(kFakes / file);
    EXPECT_EQ(c.exit_code, 0) << file << c.report.dump(2) << c.err;
    EXPECT_EQ(c.report["explain"], false) << file;
    const auto k = find_check(c.report, "explain");
    ASSERT_FALSE(k.is_null()) << file << c.report.dump(2);
    EXPECT_EQ(k["pass"], true) << file;
    EXPECT_EQ(k["detail"], "not provided") << file;
  }
  const ProcessResult r = run(bin("sg") + " plugin-check " + shell_quoted(kFakes / "fake_before_explain.so") +
                              " --calls 100");
  EXPECT_NE(r.out.find("PASS explain: not provided"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("struct 88 bytes (host 96)"), std::string::npos) << r.out;
}

TEST(PluginCheck, HelpListsTheOptionsAndExits0) {
  const ProcessResult r = run(bin("sg") + " plugin-check --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* says : {"PATH.so", "--params", "--config", "--plugin", "--calls", "--seed", "--format",
                           "Exit status: 0 every check passed, 1 a check failed, 2 a bad command line."}) {
    EXPECT_NE(r.out.find(says), std::string::npos) << says << "\n" << r.out;
  }
}

TEST(PluginCheck, ABadCommandLineNamesTheToolAndTheOption) {
  const std::string good = bin("sg") + " plugin-check " + shell_quoted(kFakes / "fake_good.so");
  struct Case {
    std::string args;
    const char* says;
  } cases[] = {
      {" --calls 0", "--calls"},
      {" --format xml", "--format"},
      {" --params 'level = 1'", "--params: a TOML inline table is expected"},
      {" --params '{ level = 1 }' --config x.toml", "--params"},
      {" --plugin", "--plugin"},
      {" --bogus", "unknown option '--bogus'"},
      {" second.so", "unexpected argument 'second.so'"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = run(good + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_EQ(r.err.rfind("sg plugin-check: ", 0), 0u) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
  }
}

TEST(PluginCheck, ABadCommandLineExits2) {
  EXPECT_EQ(run(bin("sg") + " plugin-check").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " plugin-check " + shell_quoted(kFakes / "fake_good.so") + " --calls x").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " plugin-check " + shell_quoted(kFakes / "fake_good.so") + " --format xml").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " plugin-check " + shell_quoted(kFakes / "fake_good.so") + " --params 'level = 1'").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " plugin-check " + shell_quoted(kFakes / "fake_good.so") + " --bogus").exit_code, 2);
  const ProcessResult help = run(bin("sg") + " --help");
  EXPECT_NE(help.out.find("plugin-check"), std::string::npos);
}

}  // namespace
}  // namespace sg::test
