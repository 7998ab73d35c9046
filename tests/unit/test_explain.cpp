// sg::explain (sg/explain.hpp) on real scenes of the thesis cell, through the
// built plugins' explain and the real step(); the wording of each unit; and
// the SDK's Explain, which every built-in plugin's evaluate and explain share.

#include "sg/explain.hpp"

#include <gtest/gtest.h>
#include <sg/plugin_sdk.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

constexpr double kEdge = 0.05;  // thesis cube
constexpr double kHalf = kEdge / 2;

Obj parked_gripper(bool closed = false) { return gripper("gripper_1", 0.4, 0.4, 0.4, closed); }

ObjectIndex index_of(Cell& cell, const char* id) {
  const std::optional<ObjectIndex> i = cell.state().find_object(id);
  EXPECT_TRUE(i) << id;
  return i.value_or(ObjectIndex());
}

// The explanation by names; fails the test when there is none.
Explanation explained(Cell& cell, const char* relation, const char* subject, const char* object = nullptr) {
  const std::optional<Explanation> e =
      object != nullptr ? explain(cell.state(), relation, subject, std::string_view(object))
                        : explain(cell.state(), relation, subject);
  EXPECT_TRUE(e) << relation << "(" << subject << (object ? std::string(", ") + object : "") << ")";
  return e.value_or(Explanation{});
}

// The measure named `name`, or a null one (the test then fails).
sg_measure measure(const Explanation& e, std::string_view name) {
  for (std::uint32_t i = 0; i < e.raw.measure_count; ++i) {
    if (name == e.raw.measures[i].name) return e.raw.measures[i];
  }
  ADD_FAILURE() << "no measure '" << name << "' in: " << e.text;
  return sg_measure{};
}

TEST(Explain, ACubeTwelveMillimetresAboveAnotherIsOffByItsGap) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf + kEdge + 0.012), cube("cube_2", 0, 0, kHalf)});
  ASSERT_EQ(sut.graph().count("cube_1 on_top_of cube_2"), 0u);
  const Explanation e = explained(sut, "on_top_of", "cube_1", "cube_2");
  EXPECT_FALSE(e.present);
  EXPECT_EQ(e.mode, SG_MODE_CREATE) << "absent: the create threshold decides its coming";
  EXPECT_FALSE(e.holds);
  const sg_measure gap = measure(e, "gap");
  EXPECT_NEAR(gap.value, 0.012, 1e-6);
  EXPECT_EQ(gap.threshold, 0.005) << "contact_gap_m create of config/thesis_cell.toml";
  EXPECT_EQ(gap.unit, SG_UNIT_METRES);
  EXPECT_EQ(gap.kind, SG_PARAM_UPPER);
  EXPECT_EQ(gap.met, 0);
  const sg_measure overlap = measure(e, "overlap");
  EXPECT_NEAR(overlap.value, 1.0, 1e-9);
  EXPECT_EQ(overlap.threshold, 0.2);
  EXPECT_EQ(overlap.met, 1);
  EXPECT_EQ(e.text.rfind("gap 12 mm > 5 mm (create); overlap 100 % \u2265 20 % (create); bottom tilt 0\u00b0 \u2264 10\u00b0 "
                         "(create); top tilt 0\u00b0 \u2264 10\u00b0 (create)", 0),
            0u)
      << e.text;
  EXPECT_EQ(to_sentence(sut.state(), e), "on_top_of(cube_1, cube_2) does not hold: " + e.text);
}

TEST(Explain, APresentTripletIsExplainedUnderItsDestroyThreshold) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf + kEdge), cube("cube_2", 0, 0, kHalf)});
  ASSERT_EQ(sut.graph().count("cube_1 on_top_of cube_2"), 1u);
  Explanation e = explained(sut, "on_top_of", "cube_1", "cube_2");
  EXPECT_TRUE(e.present);
  EXPECT_EQ(e.mode, SG_MODE_DESTROY);
  EXPECT_TRUE(e.holds);
  EXPECT_NEAR(measure(e, "gap").value, 0.0, 1e-6);
  EXPECT_EQ(measure(e, "gap").threshold, 0.01) << "contact_gap_m destroy";
  EXPECT_EQ(measure(e, "overlap").threshold, 0.1) << "overlap_fraction destroy";
  EXPECT_EQ(to_sentence(sut.state(), e).rfind("on_top_of(cube_1, cube_2) holds: gap 0 mm \u2264 10 mm (destroy)", 0), 0u)
      << to_sentence(sut.state(), e);

  // Lifted 7 mm: past the create gap, within the destroy gap, so it stays,
  // and the explanation says which threshold keeps it.
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf + kEdge + 0.007), cube("cube_2", 0, 0, kHalf)});
  ASSERT_EQ(sut.graph().count("cube_1 on_top_of cube_2"), 1u);
  e = explained(sut, "on_top_of", "cube_1", "cube_2");
  EXPECT_EQ(e.mode, SG_MODE_DESTROY);
  EXPECT_TRUE(e.holds);
  EXPECT_NEAR(measure(e, "gap").value, 0.007, 1e-6);
  EXPECT_EQ(e.text.rfind("gap 7 mm \u2264 10 mm (destroy)", 0), 0u) << e.text;

  // Beneath it, cube_2 rests on nothing of cube_1: in words.
  const Explanation under = explained(sut, "on_top_of", "cube_2", "cube_1");
  EXPECT_FALSE(under.holds);
  EXPECT_EQ(under.raw.measure_count, 0u);
  EXPECT_EQ(under.text, "cube_2 does not rest over cube_1");
}

TEST(Explain, ACubeTiltedOnAnotherHasNoSupportSurfaceInTheTilt) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kEdge + 0.036, rpy_deg(45, 0, 0)), cube("cube_2", 0, 0, kHalf)});
  const Explanation e = explained(sut, "on_top_of", "cube_1", "cube_2");
  EXPECT_FALSE(e.holds);
  EXPECT_EQ(e.raw.measure_count, 0u);
  EXPECT_EQ(e.text, "no support surface within 10.0\u00b0 of the vertical: cube_1 facing down or cube_2 facing up");
  EXPECT_EQ(explained(sut, "on_a_side", "cube_1").text, "angle from a side 45\u00b0 > 10\u00b0 (create)");
}

TEST(Explain, AHeldTiltedCubeIsHeldAndNotUpright) {
  Cell sut;
  const std::array<double, 4> tilted = rpy_deg(30, 0, 0);
  sut.step({gripper("gripper_1", 0.1, 0, 0.2, true), cube("cube_1", 0.1, 0, 0.2, tilted)});
  ASSERT_EQ(sut.graph().count("gripper_1 holding cube_1"), 1u);
  ASSERT_EQ(sut.graph().count("cube_1 upright"), 0u);

  const Explanation upright = explained(sut, "upright", "cube_1");
  EXPECT_EQ(upright.mode, SG_MODE_CREATE);
  EXPECT_FALSE(upright.holds);
  const sg_measure angle = measure(upright, "angle from upright");
  EXPECT_NEAR(angle.value, 30.0 * std::numbers::pi / 180.0, 1e-9);
  EXPECT_NEAR(angle.threshold, 10.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_EQ(angle.unit, SG_UNIT_RADIANS);
  EXPECT_EQ(to_sentence(sut.state(), upright), "upright(cube_1) does not hold: angle from upright 30\u00b0 > 10\u00b0 (create)");

  const Explanation holding = explained(sut, "holding", "gripper_1", "cube_1");
  EXPECT_TRUE(holding.present);
  EXPECT_TRUE(holding.holds);
  EXPECT_EQ(holding.text, "distance -25 mm \u2264 10 mm (destroy)") << "the tool point at the cube's centre";

  EXPECT_EQ(explained(sut, "held", "cube_1").text, "grippers holding it 1 \u2265 1");
  const Explanation graspable = explained(sut, "graspable", "cube_1");
  EXPECT_FALSE(graspable.holds);
  EXPECT_EQ(graspable.mode, SG_MODE_CREATE) << "derived attributes are decided in create mode";
  EXPECT_EQ(graspable.text, "objects on top of it 0 \u2264 0; grippers holding it 1 > 0");
  EXPECT_EQ(explained(sut, "closed", "gripper_1").text, "gripper_1 is closed");
}

TEST(Explain, AnOpenGripperHoldsNothingWhereverItsToolPointIs) {
  Cell sut;
  sut.step({gripper("gripper_1", 0, 0, kHalf, false), cube("cube_1", 0, 0, kHalf)});
  const Explanation e = explained(sut, "holding", "gripper_1", "cube_1");
  EXPECT_FALSE(e.holds);
  EXPECT_EQ(e.text, "distance -25 mm \u2264 0 mm (create); gripper_1 is open");
  EXPECT_EQ(explained(sut, "closed", "gripper_1").text, "gripper_1 is open");
  EXPECT_TRUE(explained(sut, "open", "gripper_1").holds);
  EXPECT_EQ(explained(sut, "upright", "gripper_1").text, "angle from upright 0\u00b0 \u2264 10\u00b0 (create)");
  EXPECT_EQ(explained(sut, "holding", "cube_1", "gripper_1").text, "cube_1 is not a gripper");
}

TEST(Explain, CloseToDisabledSaysSo) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", kEdge, 0, kHalf)});
  const Explanation e = explained(sut, "close_to", "cube_1", "cube_2");
  EXPECT_FALSE(e.holds);
  EXPECT_EQ(e.text, "close_to is disabled (distance_m create 0)");

  // Enabled, 1 cm apart: the surface distance against distance_m.
  std::string toml = immediate_thesis_text();
  const std::string disabled = "distance_m = 0.0 ";
  ASSERT_NE(toml.find(disabled), std::string::npos);
  toml.replace(toml.find(disabled), disabled.size(), "distance_m = { create = 0.02, destroy = 0.03 } ");
  Cell enabled(toml, true);
  enabled.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", kEdge + 0.01, 0, kHalf)});
  ASSERT_EQ(enabled.graph().count("cube_1 close_to cube_2"), 1u);
  const Explanation near = explained(enabled, "close_to", "cube_1", "cube_2");
  EXPECT_TRUE(near.holds);
  EXPECT_EQ(near.text, "distance 10 mm \u2264 30 mm (destroy)");
}

// The explanation answers as evaluate does, for every relation and every
// pair of a scene with stacks, a held cube, a tilted one and a cone.
TEST(Explain, AnswersAsEvaluateDoesOnEveryTripletOfAScene) {
  Cell sut;
  sut.step({gripper("gripper_1", 0.3, 0, 0.2, true), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0, 0, kHalf + kEdge + 0.004),
            cube("cube_3", 0.3, 0, 0.2, rpy_deg(20, 0, 0)), cone("cone_1", 0.15, 0, kHalf + 0.002),
            cube("cube_4", 0.15, 0.2, kHalf, rpy_deg(0, 90, 0))});
  const SceneState& state = sut.state();
  const CellModel& model = sut.model();
  int explained_count = 0;
  int admitted_count = 0;
  for (std::uint32_t r = 0; r < model.relations().size(); ++r) {
    const RelationId relation(static_cast<RelationId::rep>(r));
    const Relation& rel = model.relation(relation);
    const sg_plugin& d = model.plugins()[rel.plugin].descriptor();
    ASSERT_TRUE(explains(model, relation)) << rel.name;
    for (std::uint32_t a = 0; a < state.slot_count(); ++a) {
      for (std::uint32_t b = 0; b < state.slot_count(); ++b) {
        const bool pair = rel.kind == SG_KIND_PREDICATE;
        if (pair ? a == b : b != 0) continue;
        const ObjectIndex s(a);
        const std::optional<ObjectIndex> o = pair ? std::optional<ObjectIndex>(ObjectIndex(b)) : std::nullopt;
        const std::optional<Explanation> e = explain(state, relation, s, o);
        ASSERT_TRUE(e) << rel.name << " " << a << " " << b;
        const int32_t v = d.evaluate(model.plugins()[rel.plugin].instance(), rel.plugin_relation, e->mode,
                                     &state.object(s).view, pair ? &state.object(*o).view : nullptr, &state.host());
        EXPECT_EQ(v, e->holds ? SG_HOLDS : SG_DOES_NOT_HOLD) << to_sentence(state, *e);
        // An admitted triplet that is present holds under its destroy
        // threshold, an absent one fails its create threshold: no dwell in
        // this cell, and every pair the broadphase leaves out is too far
        // apart to hold. (What no table admits is explained all the same.)
        const TypeId ta = state.object(s).type;
        const TypeId tb = state.object(pair ? *o : s).type;
        const auto admitted = pair ? model.predicates_of(ta, tb) : model.attributes_of(ta);
        if (rel.kind != SG_KIND_DERIVED && std::find(admitted.begin(), admitted.end(), relation) != admitted.end()) {
          EXPECT_EQ(e->holds, e->present) << to_sentence(state, *e);
          ++admitted_count;
        }
        EXPECT_FALSE(e->text.empty()) << rel.name;
        ++explained_count;
      }
    }
  }
  EXPECT_GT(explained_count, 100);
  EXPECT_GT(admitted_count, 20);
}

TEST(Explain, NothingForWhatCannotBeExplained) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0.2, 0, kHalf)});
  const SceneState& state = sut.state();
  const ObjectIndex cube_1 = index_of(sut, "cube_1");
  const ObjectIndex cube_2 = index_of(sut, "cube_2");
  const RelationId on_top_of = *sut.model().find_relation("on_top_of");
  const RelationId upright = *sut.model().find_relation("upright");
  EXPECT_FALSE(explain(state, on_top_of, cube_1)) << "a predicate needs its object";
  EXPECT_FALSE(explain(state, on_top_of, cube_1, cube_1)) << "a pair of one object";
  EXPECT_FALSE(explain(state, upright, cube_1, cube_2)) << "an attribute has no object";
  EXPECT_TRUE(explain(state, upright, cube_1, cube_1)) << "... or itself";
  EXPECT_FALSE(explain(state, upright, ObjectIndex(60))) << "a slot never taken";
  EXPECT_FALSE(explain(state, upright, ObjectIndex()));
  EXPECT_FALSE(explain(state, RelationId(63), cube_1));
  EXPECT_FALSE(explain(state, "no_such_relation", "cube_1"));
  EXPECT_FALSE(explain(state, "upright", "no_such_cube"));
  EXPECT_FALSE(explain(state, "on_top_of", "cube_1", std::string_view("no_such_cube")));
  // An object that left: its slot is no longer live.
  sut.step({parked_gripper(), cube("cube_2", 0.2, 0, kHalf)}, {"cube_1"});
  EXPECT_FALSE(explain(state, upright, cube_1));
}

TEST(Explain, APluginWithoutExplainGivesNone) {
  std::string toml = immediate_thesis_text();
  toml += "\n[plugins]\nsearch_path = [\"" SG_TEST_PLUGIN_DIR "\"]\n\n[[plugin]]\nname = \"fake_good\"\n";
  // fake_good decides `always`; admit it for cubes.
  const std::string admits = "cube = [\"upright\", ";
  toml.replace(toml.find(admits), admits.size(), "cube = [\"always\", \"upright\", ");
  Cell sut(toml, true);
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf)});
  ASSERT_EQ(sut.graph().count("cube_1 always"), 1u);
  const RelationId always = *sut.model().find_relation("always");
  EXPECT_FALSE(explains(sut.model(), always));
  EXPECT_FALSE(explain(sut.state(), always, index_of(sut, "cube_1")));
  EXPECT_TRUE(explain(sut.state(), "upright", "cube_1")) << "the other plugins still explain";
}

// ------------------------------------------------------------ the wording

sg_measure m(sg_unit unit, sg_param_kind kind, double value, double threshold, bool met) {
  return sg_measure{"x", unit, kind, value, threshold, met ? 1 : 0};
}

TEST(ExplainText, EachUnitInItsWords) {
  EXPECT_EQ(to_text(m(SG_UNIT_METRES, SG_PARAM_UPPER, 0.0124, 0.005, false), SG_MODE_CREATE),
            "x 12.4 mm > 5 mm (create)");
  EXPECT_EQ(to_text(m(SG_UNIT_METRES, SG_PARAM_UPPER, -0.003, 0.01, true), SG_MODE_DESTROY),
            "x -3 mm \u2264 10 mm (destroy)");
  EXPECT_EQ(to_text(m(SG_UNIT_RADIANS, SG_PARAM_UPPER, std::numbers::pi / 6, std::numbers::pi / 18, false),
                    SG_MODE_CREATE),
            "x 30\u00b0 > 10\u00b0 (create)");
  EXPECT_EQ(to_text(m(SG_UNIT_FRACTION, SG_PARAM_LOWER, 0.64, 0.2, true), SG_MODE_CREATE),
            "x 64 % \u2265 20 % (create)");
  EXPECT_EQ(to_text(m(SG_UNIT_FRACTION, SG_PARAM_LOWER, 0.153, 0.2, false), SG_MODE_CREATE),
            "x 15.3 % < 20 % (create)");
  EXPECT_EQ(to_text(m(SG_UNIT_COUNT, SG_PARAM_LOWER, 0, 1, false), SG_MODE_CREATE), "x 0 < 1");
  EXPECT_EQ(to_text(m(SG_UNIT_COUNT, SG_PARAM_UPPER, 2, 0, false), SG_MODE_DESTROY), "x 2 > 0");
  EXPECT_EQ(to_text(m(SG_UNIT_NONE, SG_PARAM_NUMBER, 3, 3, true), SG_MODE_CREATE), "x 3 = 3 (create)");
  EXPECT_EQ(to_text(m(SG_UNIT_NONE, SG_PARAM_NUMBER, 2.5, 3, false), SG_MODE_CREATE), "x 2.5 \u2260 3 (create)");
}

TEST(ExplainText, MoreDecimalsWhenOneCannotTellValueFromThreshold) {
  EXPECT_EQ(to_text(m(SG_UNIT_METRES, SG_PARAM_UPPER, 0.00504, 0.005, false), SG_MODE_CREATE),
            "x 5.04 mm > 5 mm (create)");
  EXPECT_EQ(to_text(m(SG_UNIT_METRES, SG_PARAM_UPPER, 0.005, 0.005, true), SG_MODE_CREATE), "x 5 mm \u2264 5 mm (create)");
  EXPECT_EQ(to_text(m(SG_UNIT_METRES, SG_PARAM_UPPER, std::nan(""), 0.005, false), SG_MODE_CREATE),
            "x nan mm > 5 mm (create)");
}

TEST(ExplainText, MeasuresThenTextJoinedBySemicolons) {
  sg_explanation e{};
  EXPECT_EQ(to_text(e, SG_MODE_CREATE), "");
  e.measure_count = 2;
  e.measures[0] = sg_measure{"gap", SG_UNIT_METRES, SG_PARAM_UPPER, 0.0124, 0.005, 0};
  e.measures[1] = sg_measure{"overlap", SG_UNIT_FRACTION, SG_PARAM_LOWER, 0.64, 0.2, 1};
  EXPECT_EQ(to_text(e, SG_MODE_CREATE), "gap 12.4 mm > 5 mm (create); overlap 64 % \u2265 20 % (create)");
  const char words[] = "gripper_1 is open";
  std::memcpy(e.text, words, sizeof words);
  EXPECT_EQ(to_text(e, SG_MODE_CREATE),
            "gap 12.4 mm > 5 mm (create); overlap 64 % \u2265 20 % (create); gripper_1 is open");
  e.measure_count = 0;
  EXPECT_EQ(to_text(e, SG_MODE_CREATE), "gripper_1 is open");
  // A C plugin's bytes that are no UTF-8 are cut where they stop being so.
  const char bad[] = "tilt 10\xc2\xb0 then \xff\xfe";
  std::memcpy(e.text, bad, sizeof bad);
  EXPECT_EQ(to_text(e, SG_MODE_CREATE), "tilt 10\u00b0 then ");
}

// ------------------------------------------------------------ the SDK's Explain

TEST(SdkExplain, TheVerdictIsEveryMeasureMetAndNoFailure) {
  sdk::Explain nothing;
  EXPECT_FALSE(nothing.explaining());
  EXPECT_TRUE(nothing.measure("a", SG_UNIT_METRES, SG_PARAM_UPPER, 0.01, 0.01));
  EXPECT_TRUE(nothing.measure("b", SG_UNIT_FRACTION, SG_PARAM_LOWER, 0.5, 0.2));
  EXPECT_EQ(nothing.verdict(), SG_HOLDS);
  EXPECT_FALSE(nothing.measure("c", SG_UNIT_METRES, SG_PARAM_UPPER, std::nan(""), 1.0)) << "NaN is never met";
  EXPECT_EQ(nothing.verdict(), SG_DOES_NOT_HOLD);

  sg_explanation out;
  std::memset(&out, 0x5A, sizeof out);
  sdk::Explain why(&out);
  EXPECT_TRUE(why.explaining());
  EXPECT_EQ(out.measure_count, 0u) << "cleared";
  EXPECT_EQ(out.text[0], '\0');
  EXPECT_EQ(why.fail("cube_1", " is a gripper"), SG_DOES_NOT_HOLD);
  EXPECT_EQ(why.verdict(), SG_DOES_NOT_HOLD);
  EXPECT_STREQ(out.text, "cube_1 is a gripper");
}

TEST(SdkExplain, MeasuresPastTheBoundAreTestedNotRecorded) {
  sg_explanation out{};
  sdk::Explain why(&out);
  for (int i = 0; i < 4; ++i) why.measure("ok", SG_UNIT_NONE, SG_PARAM_UPPER, 0, 1);
  EXPECT_EQ(why.verdict(), SG_HOLDS);
  why.measure("fifth", SG_UNIT_NONE, SG_PARAM_UPPER, 2, 1);
  EXPECT_EQ(out.measure_count, SG_EXPLAIN_MAX_MEASURES);
  EXPECT_EQ(why.verdict(), SG_DOES_NOT_HOLD) << "the fifth still decides";
  // The plugin's own test (a tolerance) is what `met` says.
  sg_explanation own{};
  sdk::Explain tolerant(&own);
  EXPECT_TRUE(tolerant.measure("angle", SG_UNIT_RADIANS, SG_PARAM_UPPER, 1.0 + 1e-12, 1.0, true));
  EXPECT_EQ(own.measures[0].met, 1);
}

TEST(SdkExplain, TextPartsAndItsBound) {
  sg_explanation out{};
  sdk::Explain why(&out);
  why.note("n ", 42, " ", -7, " ", 3u, " ", 2.25, " ", -0.04, " ", sdk::Degrees{std::numbers::pi / 18}, " ",
           sdk::Millimetres{0.0125}, " ", std::string_view("view"), " ", static_cast<const char*>(nullptr));
  EXPECT_STREQ(out.text, "n 42 -7 3 2.3 0.0 10.0\u00b0 12.5 mm view ?");
  why.note("second");
  EXPECT_NE(std::string(out.text).find("?; second"), std::string::npos) << out.text;
  why.note(1e300, " ", -std::numeric_limits<double>::infinity(), " ", std::nan(""));
  EXPECT_NE(std::string(out.text).find("; huge -huge nan"), std::string::npos) << out.text;

  sg_explanation full{};
  sdk::Explain longer(&full);
  const std::string words(300, 'w');
  longer.note(std::string_view(words));
  longer.note("more");
  EXPECT_EQ(std::strlen(full.text), SG_EXPLAIN_TEXT_SIZE - 1) << "cut, never past the buffer";

  // A cut through "°" (2 bytes) drops it whole.
  sg_explanation degrees{};
  sdk::Explain cut(&degrees);
  cut.note(std::string_view(std::string(SG_EXPLAIN_TEXT_SIZE - 2, 'w')), "\u00b0");
  EXPECT_EQ(std::strlen(degrees.text), SG_EXPLAIN_TEXT_SIZE - 2) << degrees.text;
}

}  // namespace
}  // namespace sg::test

namespace sg::test {
namespace {

// A plugin whose evaluate or decide throws: the SDK returns SG_ERR_STATE
// from both entries, and nothing crosses the C boundary.
template <bool kDecides>
struct Throws {
  static constexpr const char* kName = "throws";
  static constexpr const char* kVersion = "1";
  static constexpr sg_plugin_kind kKind = SG_KIND_ATTRIBUTE;
  static constexpr sg_relation_spec kRelations[] = {{"thrown"}};
  int32_t evaluate(const sdk::Call&) const
    requires(!kDecides)
  {
    throw std::runtime_error("evaluate");
  }
  int32_t decide(const sdk::Call&, sdk::Explain&) const
    requires(kDecides)
  {
    throw std::runtime_error("decide");
  }
};

TEST(SdkExplain, AnExceptionInEvaluateOrDecideIsAnErrorStatus) {
  const sg_object_view subject{};
  const Throws<false> evaluates;
  const Throws<true> decides;
  const sg_plugin& e = sdk::descriptor<Throws<false>>;
  const sg_plugin& d = sdk::descriptor<Throws<true>>;
  EXPECT_EQ(e.evaluate(&evaluates, 0, SG_MODE_CREATE, &subject, nullptr, nullptr), SG_ERR_STATE);
  EXPECT_EQ(e.explain, nullptr) << "evaluate alone: no explain";
  EXPECT_EQ(d.evaluate(&decides, 0, SG_MODE_CREATE, &subject, nullptr, nullptr), SG_ERR_STATE);
  sg_explanation out{};
  ASSERT_NE(d.explain, nullptr);
  EXPECT_EQ(d.explain(&decides, 0, SG_MODE_CREATE, &subject, nullptr, nullptr, &out), SG_ERR_STATE);
}

}  // namespace
}  // namespace sg::test
