// The condition language: what parses, what the cell's words allow, and the
// errors a user sees (column, caret, suggestion).

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "cell_fixture.hpp"
#include "thesis_state_sets.hpp"
#include "sg/conditions/condition.hpp"
#include "sg/conditions/evaluate.hpp"

namespace sg::cond {
namespace {

const CellModel& thesis() { return test::immediate_thesis_model(); }

Condition parse_ok(std::string_view text) {
  Problem p;
  auto c = parse_condition(text, thesis(), &p);
  EXPECT_TRUE(c) << describe(p, text, "condition");
  return c ? std::move(*c) : Condition{};
}

// The problem's text as a user sees it.
std::string problem_of(std::string_view text) {
  Problem p;
  const auto c = parse_condition(text, thesis(), &p);
  EXPECT_FALSE(c) << text << " parsed";
  return describe(p, text, "condition");
}

TEST(Conditions, AtomsInTheCellsWords) {
  const Condition c = parse_ok("on_top_of(cube_1, cube_2)");
  ASSERT_EQ(c.nodes.size(), 1u);
  const Node& atom = c.nodes[c.root];
  EXPECT_EQ(atom.kind, Node::Kind::kAtom);
  EXPECT_EQ(atom.relation, "on_top_of");
  EXPECT_EQ(thesis().relation(atom.relation_id).name, "on_top_of");
  ASSERT_EQ(atom.args.size(), 2u);
  EXPECT_EQ(atom.args[0].kind, Term::Kind::kObject);
  EXPECT_EQ(atom.args[1].name, "cube_2");
  EXPECT_EQ(parse_ok("graspable(cube_1)").nodes[0].args.size(), 1u) << "an attribute takes one";
}

TEST(Conditions, ConjunctionNegationDisjunctionAndTheirPrecedence) {
  // ',' and 'and' bind tighter than 'or'; 'not' tighter than both.
  const Condition c = parse_ok("holding(gripper_1, ?x), not on_top_of(?x, cube_2) or graspable(cube_1) and open(gripper_1)");
  const Node& root = c.nodes[c.root];
  ASSERT_EQ(root.kind, Node::Kind::kOr);
  ASSERT_EQ(root.children.size(), 2u);
  const Node& left = c.nodes[root.children[0]];
  ASSERT_EQ(left.kind, Node::Kind::kAnd);
  EXPECT_EQ(c.nodes[left.children[1]].kind, Node::Kind::kNot);
  EXPECT_EQ(c.nodes[root.children[1]].kind, Node::Kind::kAnd);
  ASSERT_EQ(c.free_variables().size(), 1u);
  EXPECT_EQ(c.variables[c.free_variables()[0]].name, "x");
}

TEST(Conditions, TypedVariablesQuantifiersAndTheWildcard) {
  const Condition c = parse_ok("exists ?y:cube (on_top_of(?y, ?x:cube)), forall ?z:cone (not on_top_of(?z, ?x))");
  ASSERT_EQ(c.variables.size(), 3u);
  EXPECT_TRUE(c.variables[0].quantified);
  EXPECT_EQ(c.variables[0].type_name, "cube");
  EXPECT_FALSE(c.variables[1].quantified) << "?x is the answer";
  EXPECT_EQ(thesis().types()[c.variables[1].type->value()].name, "cube");
  EXPECT_EQ(c.free_variables(), std::vector<std::uint32_t>{1});
  parse_ok("not holding(gripper_1, _)");  // nothing held: '_' needs no binding
  parse_ok("(graspable(cube_1))");
}

TEST(Conditions, UnknownRelationsAndTypesAreNamedWithASuggestionAndACaret) {
  const std::string r = problem_of("on_topof(cube_1, cube_2)");
  EXPECT_NE(r.find("condition:1: unknown relation 'on_topof' (did you mean 'on_top_of'?)"), std::string::npos) << r;
  EXPECT_NE(r.find("\n  on_topof(cube_1, cube_2)\n  ^~~~~~~~"), std::string::npos) << r;
  const std::string t = problem_of("holding(gripper_1, ?x:cub)");
  EXPECT_NE(t.find("condition:23: unknown type 'cub' (did you mean 'cube'?); the cell's types are cone, cube, gripper"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("\n  " + std::string(22, ' ') + "^~~"), std::string::npos) << t;
}

TEST(Conditions, ArityIsTheRelationsKind) {
  EXPECT_NE(problem_of("graspable(cube_1, cube_2)").find("graspable is an attribute of one object: graspable(x)"),
            std::string::npos);
  EXPECT_NE(problem_of("on_top_of(cube_1)").find("on_top_of relates two objects: on_top_of(a, b), not 1 argument"),
            std::string::npos);
}

TEST(Conditions, NegationOnlyOverBoundVariables) {
  const std::string p = problem_of("not holding(gripper_1, ?x)");
  EXPECT_NE(p.find("?x appears only under 'not'"), std::string::npos) << p;
  EXPECT_NE(p.find("^~~~"), std::string::npos);
  // Bound beside it, by a quantifier, or in every branch of an 'or': fine.
  parse_ok("graspable(?x), not holding(gripper_1, ?x)");
  parse_ok("exists ?x (not holding(gripper_1, ?x))");
  parse_ok("(graspable(?x) or upright(?x)), not held(?x)");
  // Bound in one branch of an 'or' only: not bound.
  EXPECT_NE(problem_of("(graspable(?x) or upright(cube_1)), not held(?x)").find("?x appears only under 'not'"),
            std::string::npos);
}

TEST(Conditions, VariablesKeepOneTypeAndQuantifiedOnesStayInside) {
  EXPECT_NE(problem_of("on_top_of(?x:cube, ?y), graspable(?x:cone)").find("?x is a cube at column 11, not a cone"),
            std::string::npos);
  EXPECT_NE(problem_of("exists ?y (graspable(?y)), held(?y)").find("?y is bound by the exists/forall"),
            std::string::npos);
  EXPECT_NE(problem_of("graspable(?y), exists ?y (held(?y))").find("?y is used before this exists binds it"),
            std::string::npos);
}

TEST(Conditions, SyntaxErrorsPointAtTheColumn) {
  const std::pair<const char*, const char*> cases[] = {
      {"on_top_of(cube_1, cube_2", "expected ',' or ')' in the arguments of on_top_of"},
      {"on_top_of cube_1", "expected '(' and the arguments of on_top_of, as on_top_of(a, b)"},
      {"graspable(cube_1) graspable(cube_2)", "expected the end of the condition"},
      {"graspable(cube_1) and", "the condition ends where"},
      {"and graspable(cube_1)", "'and' needs a condition before it"},
      {"graspable(cube_1) & held(cube_1)", "unexpected character '&'"},
      {"graspable(?)", "'?' starts a variable"},
      {"exists (graspable(cube_1))", "'exists' binds variables"},
      {"exists ?y graspable(?y)", "expected '(' and the condition exists ranges over"},
      {"(graspable(cube_1)", "expected ')' to close the '(' at column 1"},
      {"graspable(,)", "expected an object id, a ?variable or _"},
      {"", "the condition ends where"},
  };
  for (const auto& [text, message] : cases) {
    const std::string p = problem_of(text);
    EXPECT_NE(p.find(message), std::string::npos) << "'" << text << "' gave:\n" << p;
    EXPECT_NE(p.find('^'), std::string::npos) << p;
  }
  Problem where;
  ASSERT_FALSE(parse_condition("graspable(cube_1) & x", thesis(), &where));
  EXPECT_EQ(where.span.column, 19u);
}

}  // namespace
}  // namespace sg::cond

// ---- Evaluation against a graph ----------------------------------------

namespace sg::cond {
namespace {

// The thesis cell after test 1's first stack: cube_1 on cube_2, the gripper
// open above, cone_1 aside; as the engine decides it.
struct Stacked {
  test::Cell cell;
  Stacked() {
    for (int k = 0; k < 3; ++k) {
      cell.step({test::gripper("gripper_1", 0.1, 0.0, 0.4, false), test::cube("cube_1", 0.1, 0.0, 0.075),
                 test::cube("cube_2", 0.1, 0.0, 0.025), test::cone("cone_1", 0.4, 0.0, 0.03)},
                k * 10'000'000);
    }
  }
  Answer check(std::string_view text) {
    Problem p;
    auto c = parse_condition(text, cell.model(), &p);
    EXPECT_TRUE(c) << describe(p, text, "condition");
    return c ? evaluate(*c, Graph::of(cell.state())) : Answer{};
  }
};

TEST(ConditionAnswers, GroundConditionsHoldOrSayWhatIsMissingAndPresent) {
  Stacked s;
  ASSERT_TRUE(s.cell.graph().count("cube_1 on_top_of cube_2")) << testing::PrintToString(s.cell.graph());
  EXPECT_TRUE(s.check("on_top_of(cube_1, cube_2), graspable(cube_1), not held(cube_1)").holds);
  const Answer a = s.check("on_top_of(cube_2, cube_1), graspable(cube_2), not on_top_of(cube_1, cube_2)");
  EXPECT_FALSE(a.holds);
  EXPECT_EQ(a.missing, (std::vector<std::string>{"on_top_of(cube_2, cube_1)", "graspable(cube_2)"}));
  EXPECT_EQ(a.present, std::vector<std::string>{"on_top_of(cube_1, cube_2)"});
  ASSERT_EQ(a.literals.size(), 3u);
  const std::string words = explain(a);
  EXPECT_NE(words.find("missing: graspable(cube_2)"), std::string::npos) << words;
  EXPECT_NE(words.find("present, must not be: on_top_of(cube_1, cube_2)"), std::string::npos) << words;
}

TEST(ConditionAnswers, FreeVariablesGiveEveryBindingAndTheCountBeside) {
  Stacked s;
  const Answer a = s.check("graspable(?x:cube)");
  ASSERT_TRUE(a.holds);
  EXPECT_EQ(a.bindings, std::vector<std::vector<std::string>>{{"cube_1"}});
  const Answer any = s.check("upright(?x)");
  EXPECT_EQ(any.binding_count, 3u) << explain(any);  // cube_1, cube_2, cone_1
  const Answer capped = evaluate(*parse_condition("upright(?x)", s.cell.model()), Graph::of(s.cell.state()), 2);
  EXPECT_EQ(capped.bindings.size(), 2u);
  EXPECT_EQ(capped.binding_count, 3u);
  const Answer pair = s.check("on_top_of(?top, ?bottom)");
  EXPECT_EQ(pair.bindings, (std::vector<std::vector<std::string>>{{"cube_1", "cube_2"}}));
}

TEST(ConditionAnswers, ANearBindingSaysWhatItLacks) {
  Stacked s;
  // Stack the cone on a graspable cube: cube_1 is graspable but the cone is
  // not held yet.
  const Answer a = s.check("graspable(?y:cube), holding(gripper_1, cone_1), not on_top_of(cone_1, ?y)");
  EXPECT_FALSE(a.holds);
  EXPECT_EQ(a.nearest, std::vector<std::string>{"cube_1"});
  EXPECT_EQ(a.missing, std::vector<std::string>{"holding(gripper_1, cone_1)"});
}

TEST(ConditionAnswers, QuantifiersAndTheWildcard) {
  Stacked s;
  EXPECT_TRUE(s.check("exists ?y:cube (on_top_of(?y, cube_2))").holds);
  EXPECT_FALSE(s.check("forall ?c:cube (graspable(?c))").holds) << "cube_2 is blocked";
  EXPECT_TRUE(s.check("forall ?c:cube (upright(?c))").holds);
  EXPECT_TRUE(s.check("not holding(gripper_1, _)").holds) << "the gripper holds nothing";
  EXPECT_TRUE(s.check("on_top_of(_, cube_2), not on_top_of(_, cube_1)").holds);
  EXPECT_TRUE(s.check("forall ?g:gripper (open(?g))").holds);
}

TEST(ConditionAnswers, AnUnknownIdDoesNotHoldAndIsWarnedOfWithTheNearest) {
  Stacked s;
  const Answer a = s.check("graspable(cube_11)");
  EXPECT_FALSE(a.holds);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_EQ(a.warnings[0], "cube_11 is not in the cell (did you mean 'cube_1'?)");
  EXPECT_TRUE(s.check("not graspable(cube_11)").holds) << "closed world: it is not graspable";
}

}  // namespace
}  // namespace sg::cond

// ---- Actions ---------------------------------------------------------------

#include "sg/conditions/action.hpp"

namespace sg::cond {
namespace {

// A graph of "x attr" / "x rel y" facts (as the acceptance states write
// them), each object's type from its id (gripper_1: gripper).
Graph graph_of(const std::set<std::string>& facts) {
  Graph g(thesis());
  auto object = [&](const std::string& id) {
    g.add_object(id, *thesis().find_type(id.substr(0, id.find('_'))));
  };
  for (const std::string& f : facts) {
    std::istringstream words(f);
    std::string s, r, o;
    words >> s >> r >> o;
    object(s);
    if (!o.empty()) object(o);
  }
  for (const std::string& f : facts) {
    std::istringstream words(f);
    std::string s, r, o;
    words >> s >> r >> o;
    g.add(s, *thesis().find_relation(r), o.empty() ? s : o);
  }
  return g;
}

std::vector<Action> thesis_actions() {
  auto actions = load_actions(test::source_config_dir() / "thesis_actions.toml", thesis());
  if (!actions) throw std::runtime_error(actions.error().message);
  return std::move(*actions);
}

const Action& action(const std::vector<Action>& all, const std::string& name) {
  return *std::find_if(all.begin(), all.end(), [&](const Action& a) { return a.name == name; });
}

// The thesis's two tests (docs/SEMANTICS.md "Acceptance"), state by state;
// each operation's pre holds in the state before it and its post in the
// state after, and in between the post does not yet hold, saying why.
TEST(Actions, TheThesisActionsHoldAcrossBothTests) {
  const std::vector<Action> all = thesis_actions();
  ASSERT_EQ(all.size(), 5u);
  // Each operation of the thesis's two tests (test::kTest1Operations), over
  // the states as SPEC writes them (test::kTest1, kTest2).
  auto expect = [&](const std::vector<test::Graph>& states, const test::Operation& s) {
    const Action& a = action(all, s.action);
    const auto pre = check_action(a, false, s.args, graph_of(states[s.before]));
    ASSERT_TRUE(pre) << pre.error().message;
    EXPECT_TRUE(pre->holds) << s.action << " pre in state " << s.before << ": " << explain(*pre);
    const auto post = check_action(a, true, s.args, graph_of(states[s.after]));
    ASSERT_TRUE(post);
    EXPECT_TRUE(post->holds) << s.action << " post in state " << s.after << ": " << explain(*post);
    for (std::size_t between = s.before; between < s.after; ++between) {
      const auto early = check_action(a, true, s.args, graph_of(states[between]));
      EXPECT_FALSE(early->holds) << s.action << " post already in state " << between;
      EXPECT_FALSE(early->missing.empty() && early->present.empty()) << "a failure says why";
    }
  };
  for (const test::Operation& s : test::kTest1Operations) expect(test::kTest1, s);
  for (const test::Operation& s : test::kTest2Operations) expect(test::kTest2, s);
  const auto& t1 = test::kTest1;
  // What fails in between says so: stacking cube_1 is not done while the
  // gripper still holds it over cube_2.
  const auto early = check_action(action(all, "stack"), true, std::vector<std::string>{"cube_1", "cube_2", "gripper_1"}, graph_of(t1[2]));
  EXPECT_EQ(early->missing, std::vector<std::string>{"open(gripper_1)"});
  EXPECT_EQ(early->present, std::vector<std::string>{"holding(gripper_1, cube_1)"});
  // And a pre that does not hold: nothing may stand on the cube to stack on.
  const auto blocked = check_action(action(all, "stack"), false, std::vector<std::string>{"cone_1", "cube_2", "gripper_1"},
                                    graph_of(t1[4]));
  EXPECT_FALSE(blocked->holds);
  EXPECT_EQ(blocked->present, std::vector<std::string>{"exists ?z (on_top_of(?z, cube_2))"});
}

// The gripper comes last in the thesis actions: left out, it is free, and
// the answer says which gripper fits.
TEST(Actions, ArgumentsLeftOutAtTheEndAreFreeAndNamed) {
  const std::vector<Action> all = thesis_actions();
  const Graph holding_cube_1 = graph_of({"gripper_1 closed", "gripper_1 holding cube_1", "cube_1 upright",
                                         "cube_1 held", "cube_2 upright", "cube_2 graspable"});
  const auto pre = check_action(action(all, "stack"), false, std::vector<std::string>{"cube_1", "cube_2"}, holding_cube_1);
  ASSERT_TRUE(pre) << pre.error().message;
  EXPECT_TRUE(pre->holds) << explain(*pre);
  EXPECT_EQ(pre->variables, std::vector<std::string>{"g"});
  ASSERT_EQ(pre->bindings.size(), 1u);
  EXPECT_EQ(pre->bindings[0], std::vector<std::string>{"gripper_1"});
  // Nothing holds cube_2: no gripper fits, and the nearest one says why.
  const auto other = check_action(action(all, "stack"), false, std::vector<std::string>{"cube_2", "cube_1"}, holding_cube_1);
  ASSERT_TRUE(other);
  EXPECT_FALSE(other->holds);
  EXPECT_EQ(other->nearest, std::vector<std::string>{"gripper_1"});
  EXPECT_EQ(other->missing, std::vector<std::string>{"holding(gripper_1, cube_2)"});
  EXPECT_EQ(signature(action(all, "stack")), "stack(?x, ?y:cube, ?g:gripper)");
}

std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("sg_" + name + "_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << text;
  return path;
}

TEST(Actions, AFileHoldsWatchesBesideActions) {
  const auto path = temp_file("watches", "[[action]]\n"
                                         "name = \"pick\"\n"
                                         "params = [\"?x\"]\n"
                                         "pre = \"graspable(?x)\"\n"
                                         "post = \"held(?x)\"\n"
                                         "\n"
                                         "[[watch]]\n"
                                         "name = \"tower_built\"\n"
                                         "condition = \"on_top_of(cube_1, cube_2), on_top_of(cone_1, cube_1)\"\n"
                                         "\n"
                                         "[[watch]]\n"
                                         "name = \"anything_held\"\n"
                                         "condition = \"held(?x)\"\n");
  const auto all = load_conditions(path, thesis());
  std::filesystem::remove(path);
  ASSERT_TRUE(all) << all.error().message;
  ASSERT_EQ(all->actions.size(), 1u);
  ASSERT_EQ(all->watches.size(), 2u);
  EXPECT_EQ(all->watches[0].name, "tower_built");
  EXPECT_EQ(all->watches[0].line, 7u);
  EXPECT_EQ(all->watches[1].condition.free_variables().size(), 1u);
  EXPECT_NE(all->find_action("pick"), nullptr);
  EXPECT_EQ(all->find_action("stack"), nullptr);
}

TEST(Actions, ABrokenWatchSaysFileLineColumn) {
  const auto path = temp_file("bad_watches", "[[watch]]\n"
                                             "name = \"w\"\n"
                                             "condition = \"on_top_of(cube_1)\"\n"
                                             "\n"
                                             "[[watch]]\n"
                                             "name = \"w\"\n"
                                             "condition = \"held(cube_1)\"\n"
                                             "\n"
                                             "[[watch]]\n"
                                             "name = \"v\"\n"
                                             "condtion = \"held(cube_1)\"\n");
  const auto all = load_conditions(path, thesis());
  std::filesystem::remove(path);
  ASSERT_FALSE(all);
  const std::string& m = all.error().message;
  const std::string f = path.string();
  EXPECT_NE(m.find(f + ":3:14: watch.w.condition: "), std::string::npos) << m;
  EXPECT_NE(m.find(f + ":6: watch[1].name: a second watch named 'w'"), std::string::npos) << m;
  EXPECT_NE(m.find(f + ":11: watch[2].condtion: unknown key (did you mean 'condition'?)"), std::string::npos) << m;
}

// The shipped cell names its actions: every tool that checks reads them.
TEST(Actions, TheThesisCellNamesItsActions) {
  auto model = test::build_model(test::shipped_thesis_text());
  ASSERT_TRUE(model) << model.error().message;
  const auto all = load_cell_conditions(*model);
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(all->actions.size(), 5u);
  EXPECT_EQ(all->file, test::source_config_dir() / "thesis_actions.toml");
}

TEST(Actions, ABrokenActionsFileSaysFileLineColumnWithACaret) {
  const std::filesystem::path path = temp_file("bad_actions", "[[action]]\n"
                      "name = \"stack\"\n"
                      "params = [\"?x:cube\", \"?y:cub\"]\n"
                      "pre = \"holding(gripper_1, ?x)\"\n"
                      "post = \"on_top_of(?x, ?y)\"\n"
                      "\n"
                      "[[action]]\n"
                      "name = \"pick\"\n"
                      "params = [\"?x\"]\n"
                      "pre = \"graspable(?x), on_topof(?x, ?z)\"\n"
                      "post = \"held(?x)\"\n"
                      "\n"
                      "[[action]]\n"
                      "name = \"drop\"\n"
                      "params = [\"?x\"]\n"
                      "pre = \"held(?x)\"\n"
                      "post = \"not held(?x), upright(?q)\"\n");
  const auto actions = load_actions(path, thesis());
  std::filesystem::remove(path);
  ASSERT_FALSE(actions);
  const std::string& m = actions.error().message;
  const std::string f = path.string();
  EXPECT_NE(m.find(f + ":3: action.stack.params[1]: unknown type 'cub' (did you mean 'cube'?)"), std::string::npos) << m;
  EXPECT_NE(m.find(f + ":10:23: action.pick.pre: unknown relation 'on_topof' (did you mean 'on_top_of'?)"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("\n  graspable(?x), on_topof(?x, ?z)\n                 ^~~~~~~~"), std::string::npos) << m;
  EXPECT_NE(m.find(f + ":17:31: action.drop.post: ?q is not a parameter of drop"), std::string::npos) << m;
  const auto wrong =
      check_action(thesis_actions()[0], false, std::vector<std::string>{"cube_1", "gripper_1", "cube_2"}, Graph(thesis()));
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().message, "pick takes at most 2 arguments, pick(?x, ?g:gripper), not 3");
  // An argument is an id: a condition or a variable in its place is refused
  // before any graph is asked (sg check and sgd's service alike).
  for (const char* arg : {"held(cube_1)", "?x", "", "cube 1"}) {
    const auto not_an_id = check_action(thesis_actions()[0], false, std::vector<std::string>{arg}, Graph(thesis()));
    ASSERT_FALSE(not_an_id) << arg;
    EXPECT_NE(not_an_id.error().message.find("is not an object id"), std::string::npos) << not_an_id.error().message;
  }
}

}  // namespace
}  // namespace sg::cond

namespace sg::cond {
namespace {

// The geometric reason (docs/CONDITIONS.md "Answers"): a failed atom says,
// in its plugin's numbers, why — against the threshold that decides its next
// change.
TEST(Reasons, AMissingAtomSaysItsMeasuresAgainstTheThreshold) {
  test::Cell cell;
  constexpr double kEdge = 0.05;
  cell.step({test::gripper("gripper_1", 0.4, 0.4, 0.4, false), test::cube("cube_1", 0, 0, 1.5 * kEdge + 0.012),
             test::cube("cube_2", 0, 0, kEdge / 2)});
  const Graph graph = Graph::of(cell.state());
  Problem p;
  const auto c = parse_condition("on_top_of(cube_1, cube_2), not upright(cube_2), on_top_of(cube_1, gripper_1), held(_)",
                                 cell.model(), &p);
  ASSERT_TRUE(c) << p.message;
  Answer a = evaluate(*c, graph);
  ASSERT_FALSE(a.holds);
  add_reasons(a, cell.state());
  // held(_) has a wildcard: no reason asked; the other three have one each.
  ASSERT_EQ(a.reasons.size(), 3u) << explain(a);
  EXPECT_EQ(a.reasons[0].atom, "on_top_of(cube_1, cube_2)");
  EXPECT_TRUE(a.reasons[0].must_hold);
  EXPECT_NE(a.reasons[0].why.find("gap 12 mm > 5 mm (create)"), std::string::npos) << a.reasons[0].why;
  EXPECT_EQ(a.reasons[1].atom, "upright(cube_2)");
  EXPECT_FALSE(a.reasons[1].must_hold);
  EXPECT_NE(a.reasons[1].why.find("(destroy)"), std::string::npos) << "present: the destroy threshold: " << a.reasons[1].why;
  EXPECT_EQ(a.reasons[2].atom, "on_top_of(cube_1, gripper_1)");
  EXPECT_EQ(a.reasons[2].why, "the cell's tables do not admit on_top_of for a cube and a gripper");
  const std::string words = explain(a);
  EXPECT_NE(words.find("missing: on_top_of(cube_1, cube_2) — gap 12 mm > 5 mm (create)"), std::string::npos) << words;
  EXPECT_NE(words.find("present, must not be: upright(cube_2) — "), std::string::npos) << words;
}

// An action's parameter given an id the graph does not hold is shown by that
// id, not as the variable.
TEST(Reasons, AGivenIdNotInTheCellIsShownByItsId) {
  const auto a = check_action(*load_actions(test::source_config_dir() / "thesis_actions.toml", thesis())->data(), false,
                              std::vector<std::string>{"cube_1", "gripper_9"}, graph_of({"cube_1 upright"}));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->missing.front(), "open(gripper_9)");
  EXPECT_NE(a->warnings.front().find("gripper_9 is not in the cell"), std::string::npos);
}

}  // namespace
}  // namespace sg::cond
