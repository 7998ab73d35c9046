// The cell-config loader and the model builder: the thesis cell loads, and
// every broken config is an error naming the file, the line and the field.

#include <gtest/gtest.h>

#include <fstream>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

std::string thesis_text() { return read_text(source_config_dir() / "thesis_cell.toml"); }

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
  EXPECT_DOUBLE_EQ(m->max_reach(), 0.03) << "holding's destroy distance is the widest reach";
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

TEST(CellConfig, FieldErrorsSayWhatWasExpected) {
  struct Case {
    std::string from, to, says;
  } cases[] = {
      {"period_ms = 10.0", "period_ms = \"fast\"", "expected a number"},
      {"period_ms = 10.0", "period_ms = -1.0", "expected a value in"},
      {"objects = 64", "objects = 0", "capacity.objects"},
      {"triplets = 1024", "triplets = 2.5", "expected a whole number"},
      {"edge_m = 0.05", "edge_m = -0.05", "positive"},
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
      {"distance_m = { create = 0.015, destroy = 0.03 }", "distance_m = { create = 0.04, destroy = 0.03 }",
       "create 0.04 is looser than destroy 0.03", "distance_m = { create = 0.04"},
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

TEST(CellConfig, AnUnreadableFileIsAnError) {
  const auto c = load_cell_config("/nonexistent/cell.toml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("/nonexistent/cell.toml"), std::string::npos);
}

}  // namespace
}  // namespace sg::test
