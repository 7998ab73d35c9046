// The cell-config loader and the model builder: the thesis cell loads, and
// every broken config is an error naming the file, the line and the field.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

std::string thesis_text() { return shipped_thesis_text(); }

// The error of building `text` as a model (empty when it builds).
std::string model_error(const std::string& text) {
  Expected<CellModel> m = build_model(text);
  return m ? std::string() : m.error().message;
}

std::string config_error(const std::string& text) {
  Expected<CellConfig> c = parse_cell_config(text, "cell.toml");
  return c ? std::string() : c.error().message;
}

void replace(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

// 1-based line of the first occurrence of `needle` in `text`.
std::uint32_t line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return static_cast<std::uint32_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1);
}

TEST(CellConfig, TheThesisCellLoads) {
  Expected<CellConfig> c = load_cell_config(source_config_dir() / "thesis_cell.toml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->name, "thesis_cell");
  EXPECT_DOUBLE_EQ(c->period_s, 0.01);
  ASSERT_NE(c->find_type("cube"), nullptr);
  EXPECT_EQ(c->find_type("cube")->shape, SG_SHAPE_BOX);
  EXPECT_DOUBLE_EQ(c->find_type("cube")->dims[2], 0.05);
  EXPECT_EQ(c->find_type("cone")->shape, SG_SHAPE_CONE);
  EXPECT_TRUE(c->find_type("gripper")->is_gripper);
  EXPECT_EQ(c->plugins.size(), 6u);
  Expected<CellModel> m = build_model(thesis_text());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->relations().size(), 12u);
  const TypeId cone = *m->find_type("cone"), cube = *m->find_type("cube");
  const RelationId upside_down = *m->find_relation("upside_down"), on_top_of = *m->find_relation("on_top_of");
  const auto cone_attrs = m->attributes_of(cone);
  EXPECT_EQ(std::count(cone_attrs.begin(), cone_attrs.end(), upside_down), 0) << "a cone is never upside_down";
  EXPECT_TRUE(m->predicates_of(cube, cone).empty() ||
              std::count(m->predicates_of(cube, cone).begin(), m->predicates_of(cube, cone).end(), on_top_of) == 0);
  EXPECT_TRUE(m->exclusive_with(*m->find_relation("upright")) >> upside_down.value() & 1u);
  EXPECT_DOUBLE_EQ(m->max_reach(), 0.01) << "on_top_of's destroy gap and holding's destroy distance";
}

TEST(CellConfig, AllShapesAreDescribedInTomlAlone) {
  const auto c = parse_cell_config(R"(
[types.tray]
shape = "box"
size_m = [0.3, 0.2, 0.02]
[types.can]
shape = "cylinder"
radius_m = 0.03
height_m = 0.1
[types.ball]
shape = "sphere"
radius_m = 0.02
)", "cell.toml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->find_type("tray")->dims[1], 0.2);
  EXPECT_EQ(c->find_type("can")->shape, SG_SHAPE_CYLINDER);
  EXPECT_EQ(c->find_type("ball")->dims[0], 0.02);
}

TEST(CellConfig, SyntaxErrorsNameFileAndLine) {
  EXPECT_EQ(config_error("[cell]\nname = \"x\"\nperiod_ms = = 3\n").rfind("cell.toml:3:", 0), 0u)
      << config_error("[cell]\nname = \"x\"\nperiod_ms = = 3\n");
}

TEST(CellConfig, UnknownKeysAreFlaggedWithASuggestion) {
  std::string text = thesis_text();
  replace(text, "period_ms = 10.0", "perod_ms = 10.0");
  const std::string e = config_error(text);
  EXPECT_NE(e.find("cell.toml:" + std::to_string(line_of(text, "perod_ms"))), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'period_ms'"), std::string::npos) << e;
}

// [cell] actions names a file beside the config (docs/CONFIGURATION.md);
// one that is not there is the config's error, said with its line.
TEST(CellConfig, AnActionsFileThatIsNotThereIsAnError) {
  std::string text = thesis_text();
  const std::size_t at = text.find("actions = \"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at, "actions = \"no_such_actions.toml\"");
  const std::string e = config_error(text);
  EXPECT_NE(e.find("cell.toml:9: cell.actions: cannot read no_such_actions.toml: no such file"), std::string::npos) << e;
  Expected<CellConfig> shipped = load_cell_config(source_config_dir() / "thesis_cell.toml");
  ASSERT_TRUE(shipped) << shipped.error().message;
  EXPECT_EQ(shipped->actions_file, source_config_dir() / "thesis_actions.toml");
}

TEST(CellConfig, FieldErrorsSayWhatWasExpected) {
  struct Case {
    std::string from, to, says;
  } cases[] = {
      {"period_ms = 10.0", "period_ms = \"fast\"", "expected a number"},
      {"period_ms = 10.0", "period_ms = -1.0", "expected a value in"},
      {"objects = 64", "objects = 0", "capacity.objects"},
      {"triplets = 1024", "triplets = 2.5", "expected an integer"},
      {"edge_m = 0.05", "edge_m = -0.05", "expected a value > 0"},
      {"shape = \"cone\"", "shape = \"cnoe\"", "did you mean 'cone'"},
      {"radius_m = 0.025\n", "", "types.cone.radius_m: missing"},
      {"angle_deg = 0.5", "angle_deg = nan", "finite"},
  };
  for (const Case& c : cases) {
    std::string text = thesis_text();
    replace(text, c.from, c.to);
    const std::string e = config_error(text);
    EXPECT_NE(e.find(c.says), std::string::npos) << c.to << " -> " << e;
    EXPECT_EQ(e.rfind("cell.toml:", 0), 0u) << e;
  }
}

TEST(CellConfig, ModelErrorsNameTheLineAtFault) {
  struct Case {
    std::string from, to, says, line_of;
  } cases[] = {
      {"surface_distance_m = { create = 0.0, destroy = 0.01 }", "surface_distance_m = { create = 0.04, destroy = 0.01 }",
       "create 0.04 is looser than destroy 0.01", "surface_distance_m = { create = 0.04"},
      {"overlap_fraction = { create = 0.2, destroy = 0.1 }", "overlap_fraction = { create = 0.05, destroy = 0.1 }",
       "create must be >= destroy", "overlap_fraction"},
      {"contact_gap_m = { create = 0.005, destroy = 0.01 }", "contact_gap_m = { create = 0.005, destroy = 5.0 }",
       "outside", "contact_gap_m"},
      {"contact_gap_m =", "contact_gapm =", "did you mean 'contact_gap_m'", "contact_gapm"},
      {"name = \"holding\"", "name = \"holdin\"", "file not found", "name = \"holdin\""},
      {"[\"gripper\", \"holding\", \"cone\"]", "[\"gripper\", \"holding\", \"pyramid\"]", "unknown type 'pyramid'",
       "\"pyramid\""},
      {"[\"cube\", \"on_top_of\", \"cube\"]", "[\"cube\", \"on_top\", \"cube\"]", "did you mean 'on_top_of'", "on_top\""},
      {"[\"cube\", \"on_top_of\", \"cube\"]", "[\"cube\", \"upright\", \"cube\"]", "is an attribute, not a predicate",
       "\"upright\", \"cube\"]"},
      {"  [\"open\", \"closed\"],", "  [\"open\", \"holding\"],", "exclusive groups hold attributes only", "[\"open\", \"holding\"]"},
      {"upright_deg = { create = 10.0, destroy = 25.0 }", "upright_deg = { create = 10.0, destroy = 70.0 }",
       "bad parameters", "name = \"orientation\""},
  };
  for (const Case& c : cases) {
    std::string text = thesis_text();
    replace(text, c.from, c.to);
    const std::string e = model_error(text);
    EXPECT_NE(e.find(c.says), std::string::npos) << c.to << " -> " << e;
    const std::string where = "test_cell.toml:" + std::to_string(line_of(text, c.line_of)) + ":";
    EXPECT_NE(e.find(where), std::string::npos) << c.to << " -> " << e << " (expected " << where << ")";
  }
}

TEST(CellConfig, APluginLoadedTwiceOrARelationDecidedTwiceIsAnError) {
  std::string text = thesis_text() + "\n[[plugin]]\nname = \"derived\"\n";
  EXPECT_NE(model_error(text).find("loaded twice"), std::string::npos) << model_error(text);
}

TEST(CellConfig, TablesImportFromTheThesisCsvForm) {
  const auto dir = std::filesystem::temp_directory_path() / "sg_csv_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "attributes.csv") << "# type,attribute,type\ncube,upright,cube\n\ncube,graspable,cube\n";
    std::ofstream(dir / "predicates.csv") << "cube,on_top_of,cube\n";
    std::ofstream(dir / "exclusive.csv") << "upright,on_a_side,upside_down\n";
    std::ofstream(dir / "bad.csv") << "cube,upright,cube\ncube,upright\n";
  }
  const std::string cell = "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n[tables]\n";
  auto c = parse_cell_config(cell + "attributes_csv = \"attributes.csv\"\npredicates_csv = \"predicates.csv\"\n"
                                    "exclusive_csv = \"exclusive.csv\"\n",
                             dir / "cell.toml");
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->admissible_attributes.size(), 2u);
  EXPECT_EQ(c->admissible_attributes[1].attribute, "graspable");
  EXPECT_EQ(c->admissible_attributes[1].pos.line, 4u);
  ASSERT_EQ(c->admissible_predicates.size(), 1u);
  EXPECT_EQ(c->admissible_predicates[0].predicate, "on_top_of");
  ASSERT_EQ(c->exclusive_attributes.size(), 1u);
  EXPECT_EQ(c->exclusive_attributes[0].attributes.size(), 3u);
  auto bad = parse_cell_config(cell + "attributes_csv = \"bad.csv\"\n", dir / "cell.toml");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad.csv:2"), std::string::npos) << bad.error().message;
  auto missing = parse_cell_config(cell + "attributes_csv = \"nope.csv\"\n", dir / "cell.toml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("nope.csv"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(CellConfig, TheThesisTablesInCsvGiveTheSameModel) {
  std::string text = thesis_text();
  text = text.substr(0, text.find("[tables.attributes]"));
  text += "[tables]\nattributes_csv = \"tables/thesis_admissible_attributes.csv\"\n"
          "predicates_csv = \"tables/thesis_admissible_predicates.csv\"\n"
          "exclusive_csv = \"tables/thesis_exclusive_attributes.csv\"\n";
  Expected<CellModel> csv = build_model(text);
  ASSERT_TRUE(csv) << csv.error().message;
  Expected<CellModel> inline_tables = build_model(thesis_text());
  ASSERT_TRUE(inline_tables);
  for (const ObjectType& t : csv->types()) {
    const TypeId a = *csv->find_type(t.name);
    EXPECT_TRUE(std::ranges::equal(csv->attributes_of(a), inline_tables->attributes_of(a))) << t.name;
    EXPECT_TRUE(std::ranges::equal(csv->derived_of(a), inline_tables->derived_of(a))) << t.name;
    for (const ObjectType& u : csv->types()) {
      const TypeId b = *csv->find_type(u.name);
      EXPECT_TRUE(std::ranges::equal(csv->predicates_of(a, b), inline_tables->predicates_of(a, b)));
    }
  }
  for (std::size_t r = 0; r < csv->relations().size(); ++r) {
    const RelationId id(static_cast<RelationId::rep>(r));
    EXPECT_EQ(csv->exclusive_with(id), inline_tables->exclusive_with(id)) << csv->relation(id).name;
  }
}

// ---- Every error class, table-driven -------------------------------------
//
// Each case edits the thesis cell (`from` -> `to`; an empty `from` appends
// `to`) and expects the error to start with "FILE:LINE: FIELD: " — LINE being
// the line of `at` in the edited text — and to contain `says`. An empty field
// expects "FILE:LINE:" only (TOML's own syntax errors: "FILE:LINE:COL: ...").
struct ErrorCase {
  std::string from, to, at, field, says;
};

std::string test_cell_file() { return (source_config_dir() / "test_cell.toml").string(); }

void expect_errors(std::span<const ErrorCase> cases) {
  for (const ErrorCase& c : cases) {
    std::string text = thesis_text();
    if (c.from.empty()) {
      text += "\n" + c.to;
    } else {
      replace(text, c.from, c.to);
    }
    ASSERT_NE(text.find(c.at), std::string::npos) << c.at;
    const std::string e = model_error(text);
    const std::string prefix = test_cell_file() + ":" + std::to_string(line_of(text, c.at)) +
                               (c.field.empty() ? std::string(":") : ": " + c.field + ": ");
    EXPECT_EQ(e.rfind(prefix, 0), 0u) << c.to << "\n  got:      " << e << "\n  expected: " << prefix << "...";
    EXPECT_NE(e.find(c.says), std::string::npos) << c.to << "\n  got: " << e << "\n  expected it to say: " << c.says;
  }
}

TEST(CellConfigErrors, WrongTomlType) {
  const ErrorCase cases[] = {
      {"name = \"thesis_cell\"", "name = 7", "name = 7", "cell.name", "expected a string, got an integer"},
      {"period_ms = 10.0", "period_ms = \"fast\"", "period_ms", "cell.period_ms", "expected a number, got a string"},
      {"distance_m = 0.001", "distance_m = [0.001]", "distance_m = [", "change_detection.distance_m",
       "expected a number, got an array"},
      {"objects = 64", "objects = \"64\"", "objects =", "capacity.objects", "expected an integer, got a string"},
      {"priority = 80", "priority = 80.5", "priority =", "realtime.priority", "expected an integer, got a floating-point number"},
      {"cpu = 1 ", "cpu = \"1\" ", "cpu =", "realtime.cpu", "expected -1 (not pinned) or a CPU number in [0, 1023], got a string"},
      {"lock_memory = true", "lock_memory = 1", "lock_memory", "realtime.lock_memory", "expected true or false, got an integer"},
      {"shape = \"cube\"", "shape = 3", "shape = 3", "types.cube.shape", "expected a string, got an integer"},
      {"edge_m = 0.05", "edge_m = \"0.05\"", "edge_m", "types.cube.edge_m", "expected a number, got a string"},
      {"", "[types.tray]\nshape = \"box\"\nsize_m = [0.2, 0.15]\n", "size_m", "types.tray.size_m",
       "expected [x, y, z], three edge lengths in metres, got 2 values"},
      {"", "[types.tray]\nshape = \"box\"\nsize_m = [0.2, \"wide\", 0.02]\n", "size_m", "types.tray.size_m[1]",
       "expected a number, got a string"},
      {"", "[plugins]\nsearch_path = \"plugins\"\n", "search_path", "plugins.search_path", "expected an array, got a string"},
      {"", "[plugin]\nname = \"x\"\n", "[plugin]\nname = \"x\"", "", "cannot redefine existing array 'plugin' as table"},
      {"name = \"holding\"", "name = 3", "name = 3", "plugin[2].name", "expected a string, got an integer"},
      {"surface_distance_m = { create = 0.0, destroy = 0.01 }", "surface_distance_m = \"close\"", "\"close\"",
       "plugin 'holding'.surface_distance_m", "expected a number, got a string"},
      {"surface_distance_m = { create = 0.0, destroy = 0.01 }", "surface_distance_m = { create = true, destroy = 0.01 }",
       "create = true", "plugin 'holding'.surface_distance_m.create", "expected a number, got a boolean"},
      {"gripper = [\"open\", \"closed\"]", "gripper = \"open\"", "gripper = \"open\"", "tables.attributes.gripper",
       "expected an array, got a string"},
      {"[\"cube\", \"close_to\", \"cube\"],", "\"cube\",", "\"cube\",\n", "tables.predicates[4]",
       "expected an array, got a string"},
      {"[\"cube\", \"close_to\", \"cube\"]", "[\"cube\", \"close_to\"]", "[\"cube\", \"close_to\"]", "tables.predicates[4]",
       "expected [subject_type, predicate, object_type], got 2 names"},
  };
  expect_errors(cases);
}

TEST(CellConfigErrors, OutOfRange) {
  const ErrorCase cases[] = {
      {"period_ms = 10.0", "period_ms = 0.0", "period_ms", "cell.period_ms", "expected a value in [0.01, 60000] ms, got 0"},
      {"stale_after_ms = 1000.0", "stale_after_ms = 10.0", "stale_after_ms", "cell.stale_after_ms",
       "stale_after_ms 10 is not longer than period_ms 10"},
      {"stale_after_ms = 1000.0", "stale_after_ms = 0.5", "stale_after_ms", "cell.stale_after_ms",
       "expected a value in [1, 3.6e+06] ms, got 0.5"},
      {"distance_m = 0.001", "distance_m = 2.0", "distance_m = 2", "change_detection.distance_m",
       "expected a value in [0, 1] m, got 2"},
      {"angle_deg = 0.5", "angle_deg = 95.0", "angle_deg", "change_detection.angle_deg", "[0, 90] degrees, got 95"},
      {"angle_deg = 0.5", "angle_deg = nan", "angle_deg", "change_detection.angle_deg", "expected a finite number"},
      {"angle_deg = 0.5", "angle_deg = inf", "angle_deg", "change_detection.angle_deg", "expected a finite number"},
      {"objects = 64", "objects = 0", "objects", "capacity.objects", "expected an integer in [1, 100000], got 0"},
      {"objects = 64", "objects = 5000000", "objects", "capacity.objects", "in [1, 100000], got 5000000"},
      {"triplets = 1024", "triplets = 50000000", "triplets", "capacity.triplets", "in [1, 1000000], got 50000000"},
      {"priority = 80", "priority = 0", "priority", "realtime.priority", "expected an integer in [1, 99], got 0"},
      {"cpu = 1 ", "cpu = -2 ", "cpu =", "realtime.cpu", "got -2"},
      {"policy = \"try\"", "policy = \"tyr\"", "policy", "realtime.policy", "(did you mean 'try'?)"},
      {"edge_m = 0.05", "edge_m = 0.0", "edge_m", "types.cube.edge_m", "expected a value > 0 metres, got 0"},
      {"edge_m = 0.05", "edge_m = 500.0", "edge_m", "types.cube.edge_m", "expected at most 100 metres, got 500"},
      {"radius_m = 0.025", "radius_m = -0.025", "radius_m", "types.cone.radius_m", "expected a value > 0 metres, got -0.025"},
      {"", "[types.tray]\nshape = \"box\"\nsize_m = [0.2, 0.15, 0.0]\n", "size_m", "types.tray.size_m[2]",
       "expected a value > 0 metres, got 0"},
      {"shape = \"cone\"", "shape = \"cnoe\"", "cnoe", "types.cone.shape", "unknown shape 'cnoe' (did you mean 'cone'?)"},
      {"contact_gap_m = { create = 0.005, destroy = 0.01 }", "contact_gap_m = { create = 0.005, destroy = 5.0 }",
       "contact_gap_m", "plugin 'on_top_of'.contact_gap_m", "5 is outside [0, 0.1]"},
      {"face_tilt_deg = { create = 10.0, destroy = 20.0 }", "face_tilt_deg = -1.0", "face_tilt_deg",
       "plugin 'on_top_of'.face_tilt_deg", "-1 is outside [0, 45]"},
  };
  expect_errors(cases);
}

TEST(CellConfigErrors, CreateMustBeTheStricterThreshold) {
  const ErrorCase cases[] = {
      // UPPER (a distance, an angle): the value must stay below; create <= destroy.
      {"surface_distance_m = { create = 0.0, destroy = 0.01 }", "surface_distance_m = { create = 0.04, destroy = 0.01 }",
       "create = 0.04", "plugin 'holding'.surface_distance_m", "create 0.04 is looser than destroy 0.01"},
      {"face_tilt_deg = { create = 10.0, destroy = 20.0 }", "face_tilt_deg = { create = 30.0, destroy = 20.0 }",
       "face_tilt_deg", "plugin 'on_top_of'.face_tilt_deg", "so create must be <= destroy"},
      // LOWER (an overlap fraction): the value must reach; create >= destroy.
      {"overlap_fraction = { create = 0.2, destroy = 0.1 }", "overlap_fraction = { create = 0.05, destroy = 0.1 }",
       "overlap_fraction", "plugin 'on_top_of'.overlap_fraction", "so create must be >= destroy"},
  };
  expect_errors(cases);
  // Equal values are no hysteresis, not an error, in either direction.
  std::string text = thesis_text();
  replace(text, "surface_distance_m = { create = 0.0, destroy = 0.01 }", "surface_distance_m = { create = 0.01, destroy = 0.01 }");
  replace(text, "overlap_fraction = { create = 0.2, destroy = 0.1 }", "overlap_fraction = 0.15");
  EXPECT_EQ(model_error(text), "");
}

TEST(CellConfigErrors, UnknownAndMissingKeys) {
  const ErrorCase cases[] = {
      {"[change_detection]", "[change_detetcion]", "[change_detetcion]", "change_detetcion",
       "unknown key (did you mean 'change_detection'?)"},
      {"period_ms = 10.0", "perod_ms = 10.0", "perod_ms", "cell.perod_ms", "(did you mean 'period_ms'?); expected one of"},
      {"angle_deg = 0.5", "angle_dg = 0.5", "angle_dg", "change_detection.angle_dg", "(did you mean 'angle_deg'?)"},
      {"objects = 64", "object = 64", "object =", "capacity.object", "(did you mean 'objects'?)"},
      {"priority = 80", "priorty = 80", "priorty", "realtime.priorty", "(did you mean 'priority'?)"},
      {"edge_m = 0.05", "edge = 0.05", "edge =", "types.cube.edge", "(did you mean 'edge_m'?)"},
      {"height_m = 0.05", "heigth_m = 0.05", "heigth_m", "types.cone.heigth_m", "(did you mean 'height_m'?)"},
      {"shape = \"gripper\"", "shape = \"gripper\"\nradius_m = 0.01", "radius_m = 0.01", "types.gripper.radius_m",
       "unknown key; expected one of: shape"},
      {"", "[types.tray]\nshape = \"box\"\nsizes_m = [0.2, 0.15, 0.02]\n", "sizes_m", "types.tray.sizes_m",
       "(did you mean 'size_m'?)"},
      {"", "[types.ball]\nshape = \"sphere\"\nradius = 0.02\n", "radius =", "types.ball.radius", "(did you mean 'radius_m'?)"},
      {"", "[plugins]\nsearch_paths = [\"plugins\"]\n", "search_paths", "plugins.search_paths", "(did you mean 'search_path'?)"},
      {"surface_distance_m = { create = 0.0, destroy = 0.01 }", "surface_distance_m = { create = 0.0, destory = 0.01 }",
       "destory", "plugin 'holding'.surface_distance_m.destory", "unknown key (did you mean 'destroy'?)"},
      {"contact_gap_m =", "contact_gapm =", "contact_gapm", "plugin 'on_top_of'.contact_gapm",
       "unknown parameter (did you mean 'contact_gap_m'?); it takes: contact_gap_m, face_tilt_deg, overlap_fraction"},
      {"name = \"gripper_state\"", "name = \"gripper_state\"\nlevel = 1.0", "level", "plugin 'gripper_state'.level",
       "this plugin takes no parameters"},
      {"exclusive = [", "exclusve = [", "exclusve", "tables.exclusve", "(did you mean 'exclusive'?)"},
      {"shape = \"cube\"\n", "", "[types.cube]", "types.cube.shape", "missing: one of box, cube"},
      {"radius_m = 0.025\n", "", "[types.cone]", "types.cone.radius_m", "missing: a cone needs it"},
      {"[[plugin]]\nname = \"holding\"\n", "[[plugin]]  # holding, unnamed\n", "# holding, unnamed", "plugin[2].name",
       "missing: the plugin to load"},
      {"surface_distance_m = { create = 0.0, destroy = 0.01 }", "surface_distance_m = { create = 0.0 }", "create = 0.0 }",
       "plugin 'holding'.surface_distance_m", "missing destroy"},
  };
  expect_errors(cases);
}

TEST(CellConfigErrors, TablesNameKnownTypesAndRelations) {
  const ErrorCase cases[] = {
      {"cone = [\"upright\"", "cnoe = [\"upright\"", "cnoe =", "tables.attributes.cnoe",
       "unknown type 'cnoe' (did you mean 'cone'?) (declare it as [types.cnoe])"},
      {"[\"gripper\", \"holding\", \"cone\"]", "[\"gripper\", \"holding\", \"pyramid\"]", "pyramid", "tables.predicates[1]",
       "unknown type 'pyramid'"},
      {"\"stacked\", \"graspable\"]", "\"stacked\", \"graspble\"]", "graspble", "tables.attributes.cube",
       "unknown relation 'graspble' (did you mean 'graspable'?); no loaded plugin decides it (they decide: open, closed,"},
      // close_to is a relation of the vocabulary, but with its plugin gone no plugin provides it.
      {"[[plugin]]\nname = \"close_to\"\ndistance_m = 0.0", "", "[\"cube\", \"close_to\"", "tables.predicates[4]",
       "unknown relation 'close_to'; no loaded plugin decides it"},
      {"[\"open\", \"closed\"],", "[\"open\", \"clsoed\"],", "clsoed", "tables.exclusive[1]", "(did you mean 'closed'?)"},
      {"gripper = [\"open\", \"closed\"]", "gripper = [\"open\", \"holding\"]", "gripper = [", "tables.attributes.gripper",
       "'holding' is a predicate, not an attribute: list it in tables.predicates"},
      {"[\"cube\", \"on_top_of\", \"cube\"]", "[\"cube\", \"upright\", \"cube\"]", "\"upright\", \"cube\"]",
       "tables.predicates[2]", "'upright' is an attribute, not a predicate: list it in tables.attributes"},
      {"[\"open\", \"closed\"],", "[\"open\", \"holding\"],", "[\"open\", \"holding\"]", "tables.exclusive[1]",
       "'holding' is a predicate; exclusive groups hold attributes only"},
  };
  expect_errors(cases);
}

TEST(CellConfigErrors, Duplicates) {
  const std::string file = test_cell_file();
  const ErrorCase cases[] = {
      // TOML itself refuses a key or a table defined twice.
      {"", "[types.cube]\nshape = \"cube\"\nedge_m = 0.06\n", "[types.cube]\nshape = \"cube\"\nedge_m = 0.06", "",
       "types.cube"},
      {"surface_distance_m = { create = 0.0, destroy = 0.01 }",
       "surface_distance_m = { create = 0.0, destroy = 0.01 }\nsurface_distance_m = 0.02", "surface_distance_m = 0.02", "", "surface_distance_m"},
      {"[\"cube\", \"close_to\", \"cone\"],", "[\"cube\", \"close_to\", \"cube\"],", "[\"cube\", \"close_to\", \"cube\"],\n  [\"cone\"",
       "tables.predicates[5]", "the triplet [cube, close_to, cube] is listed twice (first at " + file + ":"},
      {"\"on_a_side\", \"upside_down\", \"held\"", "\"upright\", \"upside_down\", \"held\"", "cube = [",
       "tables.attributes.cube", "'upright' for type 'cube' is listed twice (first at " + file + ":"},
      {"[\"open\", \"closed\"],", "[\"open\"],", "[\"open\"],", "tables.exclusive[1]",
       "expected a group of at least two attributes, got 1; a group of one excludes nothing"},
      {"[\"open\", \"closed\"],", "[\"open\", \"open\"],", "[\"open\", \"open\"]", "tables.exclusive[1]",
       "'open' appears twice in the group"},
      {"[\"graspable\", \"blocked\"],", "[\"blocked\", \"stacked\"],", "[\"blocked\", \"stacked\"]", "tables.exclusive[4]",
       "the same group is listed twice (first at " + file + ":"},
      {"", "[[plugin]]\nname = \"derived\"  # again\n", "# again", "", "plugin 'derived' is loaded twice"},
  };
  expect_errors(cases);
  // An attribute in two groups is how the thesis says "graspable excludes held,
  // and blocked" (both are in the thesis cell, which builds).
  EXPECT_EQ(model_error(thesis_text()), "");
}

TEST(CellConfigErrors, CsvTables) {
  const auto dir = std::filesystem::temp_directory_path() / "sg_csv_errors_test";
  std::filesystem::create_directories(dir);
  const std::string cell = "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n[[plugin]]\nname = \"orientation\"\n"
                           "[[plugin]]\nname = \"on_top_of\"\n";
  struct CsvCase {
    std::string tables;  // the [tables] section
    std::string csv;     // written to t.csv
    std::string where;   // "cell.toml:LINE" or "t.csv:LINE"
    std::string field;
    std::string says;
  } cases[] = {
      {"attributes_csv = \"nope.csv\"\n", "", "cell.toml:9", "tables.attributes_csv",
       "cannot read " + (dir / "nope.csv").string() + ": no such file"},
      {"predicates_csv = \"t.csv\"\n", "cube,on_top_of,cube\n# a comment\ncube,on_top_of\n", "t.csv:3",
       "tables.predicates_csv", "expected 3 fields 'subject_type,predicate,object_type', got 2 fields in 'cube,on_top_of'"},
      {"predicates_csv = \"t.csv\"\n", "cube,on_top_of,cube,cube\n", "t.csv:1", "tables.predicates_csv", "got 4 fields"},
      {"attributes_csv = \"t.csv\"\n", "\ncube,upright\n", "t.csv:2", "tables.attributes_csv",
       "expected 3 fields 'type,attribute,type', got 2 fields"},
      {"attributes_csv = \"t.csv\"\n", "cube,upright,cone\n", "t.csv:1", "tables.attributes_csv",
       "expected the type repeated ('type,attribute,type'), got 'cube' and 'cone'"},
      {"attributes_csv = \"t.csv\"\n", "cube,,cube\n", "t.csv:1", "tables.attributes_csv", "field 2 is empty"},
      {"exclusive_csv = \"t.csv\"\n", "upright,on_a_side\nupright\n", "t.csv:2", "tables.exclusive_csv",
       "got 1 field in 'upright'; a group of one excludes nothing"},
      // Model-level errors in a CSV row name the CSV file and its line too.
      {"attributes_csv = \"t.csv\"\n", "cube,upright,cube\ncub,upright,cub\n", "t.csv:2", "tables.attributes_csv",
       "unknown type 'cub' (did you mean 'cube'?)"},
      {"predicates_csv = \"t.csv\"\n", "cube,on_top,cube\n", "t.csv:1", "tables.predicates_csv",
       "unknown relation 'on_top' (did you mean 'on_top_of'?)"},
      {"attributes_csv = \"t.csv\"\n[tables.attributes]\ncube = [\"upright\"]\n", "cube,upright,cube\n", "t.csv:1",
       "tables.attributes_csv", "'upright' for type 'cube' is listed twice (first at " + (dir / "cell.toml").string() + ":11)"},
  };
  for (const CsvCase& c : cases) {
    std::ofstream(dir / "t.csv") << c.csv;
    const std::string text = cell + "[tables]\n" + c.tables;
    std::string e;
    Expected<CellConfig> config = parse_cell_config(text, dir / "cell.toml");
    if (!config) {
      e = config.error().message;
    } else {
      const std::filesystem::path dirs[] = {plugin_dir()};
      Expected<CellModel> m = CellModel::build(*config, dirs);
      e = m ? std::string() : m.error().message;
    }
    const std::string prefix = (dir / c.where).string() + ": " + c.field + ": ";
    EXPECT_EQ(e.rfind(prefix, 0), 0u) << c.csv << "\n  got:      " << e << "\n  expected: " << prefix << "...";
    EXPECT_NE(e.find(c.says), std::string::npos) << c.csv << "\n  got: " << e << "\n  expected it to say: " << c.says;
  }
  std::filesystem::remove_all(dir);
}

// Every cell config shipped in config/ and examples/ loads and binds (scenario
// files, which name a cell rather than describe one, are sg-sim's).
TEST(CellConfig, EveryShippedCellConfigLoads) {
  const std::filesystem::path root = source_config_dir().parent_path();
  std::vector<std::filesystem::path> cells;
  for (const char* dir : {"config", "examples"}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root / dir)) {
      if (entry.path().extension() != ".toml") continue;
      const std::string text = read_text(entry.path());
      if (text.find("[types.") != std::string::npos && text.find("[scenario]") == std::string::npos) {
        cells.push_back(entry.path());
      }
    }
  }
  ASSERT_GE(cells.size(), 2u) << "config/thesis_cell.toml and examples/plugins/inside/cell.toml at least";
  EXPECT_NE(std::find(cells.begin(), cells.end(), root / "config" / "thesis_cell.toml"), cells.end());
  for (const auto& file : cells) {
    Expected<CellConfig> c = load_cell_config(file);
    ASSERT_TRUE(c) << c.error().message;
    // The example's own plugin, `inside`, is built by its own project
    // (tests/install); the rest of that cell must bind to the built plugins.
    std::erase_if(c->plugins, [](const PluginConfig& p) { return p.name == "inside"; });
    std::erase_if(c->admissible_predicates, [](const PredicateEntry& e) { return e.predicate == "inside"; });
    std::vector<std::filesystem::path> dirs = {plugin_dir()};
    Expected<CellModel> m = CellModel::build(*c, dirs);
    EXPECT_TRUE(m) << file << ": " << m.error().message;
  }
}

TEST(CellConfig, AnUnreadableFileIsAnError) {
  const auto c = load_cell_config("/nonexistent/cell.toml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("/nonexistent/cell.toml"), std::string::npos);
}

}  // namespace
}  // namespace sg::test
