// The fast path of the condition language: the indexed graph kept up to date
// change by change, the compiled Evaluator (which must agree with the
// explaining evaluate() on every graph and condition), and watches.

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "cell_fixture.hpp"
#include "sg/conditions/evaluate.hpp"
#include "sg/conditions/evaluator.hpp"
#include "sg/conditions/watch.hpp"

namespace sg::cond {
namespace {

const CellModel& thesis() { return test::immediate_thesis_model(); }

Condition parse_ok(std::string_view text) {
  Problem p;
  auto c = parse_condition(text, thesis(), &p);
  EXPECT_TRUE(c) << describe(p, text, "condition");
  return c ? std::move(*c) : Condition{};
}

Evaluator compiled(std::string_view text) {
  auto e = Evaluator::compile(parse_ok(text));
  if (!e) throw std::runtime_error(e.error().message);
  return std::move(*e);
}

RelationId rel(std::string_view name) { return *thesis().find_relation(name); }
TypeId type(std::string_view name) { return *thesis().find_type(name); }

// ---- Random graphs and conditions -------------------------------------------

struct Words {
  std::vector<std::string> attributes, relations;
  Words() {
    for (const Relation& r : thesis().relations()) {
      (r.kind == SG_KIND_PREDICATE ? relations : attributes).push_back(r.name);
    }
  }
};

// A graph of 2-7 objects (cubes, cones, grippers; some removed again, so
// that numbers have holes) with triplets at a random density.
Graph random_graph(std::mt19937_64& rng, const Words& w) {
  Graph g(thesis());
  const char* types[] = {"cube", "cone", "gripper"};
  std::uniform_int_distribution<int> objects(2, 7);
  const int n = objects(rng);
  std::vector<std::uint32_t> live;
  for (int i = 0; i < n; ++i) {
    const char* t = types[rng() % 3];
    if (auto o = g.add_object(std::string(t) + "_" + std::to_string(i + 1), type(t))) live.push_back(*o);
  }
  const double density = std::uniform_real_distribution<double>(0.05, 0.5)(rng);
  std::bernoulli_distribution coin(density);
  for (const std::uint32_t s : live) {
    for (const auto& a : w.attributes) {
      if (coin(rng)) g.insert(s, rel(a), s);
    }
    for (const std::uint32_t o : live) {
      for (const auto& r : w.relations) {
        if (s != o && coin(rng)) g.insert(s, rel(r), o);
      }
    }
  }
  if (rng() % 3 == 0) g.remove_object(live[rng() % live.size()]);
  return g;
}

// A condition in the language's grammar over a few variables, ids (one
// of them not in any graph) and the wildcard; many fail the negation rule
// and are skipped by the caller.
struct ConditionMaker {
  std::mt19937_64& rng;
  const Words& w;
  std::vector<std::string> vars{"a", "b", "c"};
  std::map<std::string, std::string> typed;  // a variable's type, given on every use
  int quantified = 0;

  std::string term(const std::vector<std::string>& scope) {
    const auto pick = rng() % 10;
    if (pick < 6 && !scope.empty()) {
      const std::string& v = scope[rng() % scope.size()];
      const auto t = typed.find(v);
      return "?" + v + (t == typed.end() ? "" : ":" + t->second);
    }
    if (pick < 8) {
      const char* ids[] = {"cube_1", "cone_2", "gripper_3", "cube_4", "cube_9"};
      return ids[rng() % 5];
    }
    return "_";
  }
  std::string atom(const std::vector<std::string>& scope) {
    if (rng() % 3 == 0) return w.attributes[rng() % w.attributes.size()] + "(" + term(scope) + ")";
    return w.relations[rng() % w.relations.size()] + "(" + term(scope) + ", " + term(scope) + ")";
  }
  std::string literal(std::vector<std::string> scope, int depth) {
    const auto pick = rng() % 10;
    if (depth > 1 || pick < 4) return atom(scope);
    if (pick < 6) return "not " + atom(scope);
    if (pick < 7) return "(" + conjunction(scope, depth + 1) + " or " + conjunction(scope, depth + 1) + ")";
    const std::string q = "q" + std::to_string(++quantified);
    if (rng() % 2 == 0) typed[q] = rng() % 2 == 0 ? "cube" : "cone";
    scope.push_back(q);
    const auto t = typed.find(q);
    const std::string head = (pick < 9 ? "exists ?" : "forall ?") + q + (t == typed.end() ? "" : ":" + t->second);
    return (pick == 9 && rng() % 2 == 0 ? "not " : "") + head + " (" + conjunction(scope, depth + 1) + ")";
  }
  std::string conjunction(const std::vector<std::string>& scope, int depth) {
    std::string out = literal(scope, depth);
    const auto more = rng() % 3;
    for (std::uint64_t i = 0; i < more; ++i) out += ", " + literal(scope, depth);
    return out;
  }
  std::string make() {
    typed.clear();
    quantified = 0;
    const std::size_t n = 1 + rng() % 3;
    std::vector<std::string> scope(vars.begin(), vars.begin() + static_cast<std::ptrdiff_t>(n));
    for (const auto& v : scope) {
      if (rng() % 3 == 0) typed[v] = rng() % 2 == 0 ? "cube" : "gripper";
    }
    return conjunction(rng() % 4 == 0 ? std::vector<std::string>{} : scope, 0);
  }
};

TEST(FastConditions, TheEvaluatorAgreesWithEvaluateOnRandomGraphsAndConditions) {
  std::mt19937_64 rng(20261222);
  const Words w;
  ConditionMaker make{rng, w, {"a", "b", "c"}, {}, 0};
  std::size_t checked = 0, held = 0, counted_many = 0;
  for (int round = 0; round < 600; ++round) {
    const Graph g = random_graph(rng, w);
    for (int k = 0; k < 12; ++k) {
      const std::string text = make.make();
      auto c = parse_condition(text, thesis());
      if (!c) continue;
      const Answer slow = evaluate(*c, g, 0);
      auto fast = Evaluator::compile(*c);
      ASSERT_TRUE(fast);
      ASSERT_EQ(fast->holds(g), slow.holds) << text;
      ASSERT_EQ(fast->count(g), slow.binding_count) << text;
      // Bounded: it stops at the limit.
      ASSERT_EQ(fast->count(g, 2), std::min<std::uint64_t>(slow.binding_count, 2)) << text;
      ++checked;
      held += slow.holds ? 1 : 0;
      counted_many += slow.binding_count > 2 ? 1 : 0;
    }
  }
  // The generator must make conditions of every outcome, or this proves little.
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(held, checked / 10);
  EXPECT_LT(held, checked - checked / 10);
  EXPECT_GT(counted_many, 50u);
}

TEST(FastConditions, GivenVariablesAgreeWithEvaluateGiven) {
  std::mt19937_64 rng(7);
  const Words w;
  // As an action's pre: ?x and ?y are its parameters.
  const std::vector<std::string> params = {"x", "y"};
  const Condition c = *parse_condition("holding(?g:gripper, ?x), not on_top_of(?x, ?y), not exists ?z (on_top_of(?z, ?y))",
                                       thesis(), nullptr, params);
  std::size_t held = 0;
  for (int round = 0; round < 200; ++round) {
    const Graph g = random_graph(rng, w);
    for (const char* x : {"cube_1", "cone_2", "cube_9"}) {
      for (const char* y : {"cube_1", "cube_4", "gripper_3"}) {
        const Answer slow = evaluate(c, g, {{"x", x}, {"y", y}}, 0);
        Evaluator e = *Evaluator::compile(c);
        e.give(1, g.find(x).value_or(Evaluator::kMissing));
        e.give(2, g.find(y).value_or(Evaluator::kMissing));
        ASSERT_EQ(e.count(g), slow.binding_count) << x << " " << y;
        held += slow.holds ? 1 : 0;
        e.forget();
        ASSERT_EQ(e.count(g), evaluate(c, g, 0).binding_count);
      }
    }
  }
  EXPECT_GT(held, 10u);
}

// ---- The graph, kept change by change ---------------------------------------

// Every (s, r, o) of `a` and `b` agrees, with the counts and adjacency.
void expect_same(const Graph& a, const Graph& b, const Words& w) {
  ASSERT_EQ(a.object_count(), b.object_count());
  ASSERT_EQ(a.triplet_count(), b.triplet_count());
  for (const std::uint32_t s : a.objects()) {
    const auto bs = b.find(a.id(s));
    ASSERT_TRUE(bs) << a.id(s);
    for (const std::uint32_t o : a.objects()) {
      const std::uint32_t bo = *b.find(a.id(o));
      for (const auto& names : {w.attributes, w.relations}) {
        for (const auto& r : names) {
          ASSERT_EQ(a.holds(rel(r), s, o), b.holds(rel(r), *bs, bo)) << a.id(s) << " " << r << " " << a.id(o);
        }
      }
    }
    for (const auto& r : w.relations) {
      ASSERT_EQ(a.count_from(rel(r), s), b.count_from(rel(r), *bs));
      ASSERT_EQ(a.count_to(rel(r), s), b.count_to(rel(r), *bs));
    }
  }
}

TEST(FastConditions, AReservedGraphKeptByChangesIsTheGraphBuiltAfresh) {
  std::mt19937_64 rng(99);
  const Words w;
  Graph kept(thesis());
  kept.reserve(12, 200);
  std::set<std::tuple<std::string, std::string, std::string>> facts;
  std::set<std::string> objects;
  const Condition query = parse_ok("on_top_of(?x:cube, ?y), on_top_of(?y, ?z), not holding(_, ?x)");
  Evaluator fast = *Evaluator::compile(query);
  for (int op = 0; op < 3000; ++op) {
    const std::string id = "cube_" + std::to_string(rng() % 14);
    const auto pick = rng() % 10;
    if (pick < 2) {
      const bool added = kept.add_object(id, type("cube")).has_value();
      EXPECT_EQ(added, objects.size() < 12 && objects.count(id) == 0) << id;
      if (added) objects.insert(id);
    } else if (pick == 2) {
      if (const auto o = kept.find(id)) {
        kept.remove_object(*o);
        objects.erase(id);
        std::erase_if(facts, [&](const auto& f) { return std::get<0>(f) == id || std::get<2>(f) == id; });
      }
    } else {
      const std::string other = "cube_" + std::to_string(rng() % 14);
      const std::string& r = pick < 6 ? w.relations[rng() % w.relations.size()] : w.attributes[rng() % w.attributes.size()];
      const std::string& o = pick < 6 ? other : id;
      const auto s_n = kept.find(id), o_n = kept.find(o);
      if (rng() % 3 == 0) {
        if (s_n && o_n) kept.remove(*s_n, rel(r), *o_n);
        facts.erase({id, r, o});
      } else if (s_n && o_n && (facts.size() < 200 || facts.count({id, r, o}) != 0)) {
        ASSERT_TRUE(kept.insert(*s_n, rel(r), *o_n));
        facts.insert({id, r, o});
      }
    }
    if (op % 50 == 0) {
      Graph fresh(thesis());
      for (const auto& x : objects) fresh.add_object(x, type("cube"));
      for (const auto& [s, r, o] : facts) fresh.add(s, rel(r), o);
      expect_same(kept, fresh, w);
      EXPECT_EQ(fast.count(kept), evaluate(query, fresh, 0).binding_count);
    }
  }
  EXPECT_EQ(kept.object_capacity(), 12u) << "a reserved graph does not grow";
  EXPECT_GT(kept.refused(), 0u) << "objects beyond the capacity were refused and counted";
}

TEST(FastConditions, BeyondTheReservedCapacityIsRefusedAndCounted) {
  Graph g(thesis());
  g.reserve(2, 1);
  const auto a = g.add_object("cube_1", type("cube"));
  const auto b = g.add_object("cube_2", type("cube"));
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(g.add_object("cube_3", type("cube"))) << "two objects fit";
  EXPECT_EQ(g.refused(), 1u);
  EXPECT_TRUE(g.insert(*a, rel("on_top_of"), *b));
  EXPECT_TRUE(g.insert(*a, rel("on_top_of"), *b)) << "there already: not a second triplet";
  EXPECT_FALSE(g.insert(*b, rel("upright"), *b)) << "one triplet fits";
  EXPECT_EQ(g.refused(), 2u);
  EXPECT_TRUE(g.remove(*a, rel("on_top_of"), *b));
  EXPECT_TRUE(g.insert(*b, rel("upright"), *b)) << "room again";
  EXPECT_FALSE(g.add_object("cube_1", type("cube"))) << "an id once";
  EXPECT_EQ(g.triplet_capacity(), 1u);
  // Unreserved, a graph grows.
  Graph grows(thesis());
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(grows.add_object("cube_" + std::to_string(i), type("cube")));
  for (std::uint32_t i = 1; i < 100; ++i) ASSERT_TRUE(grows.insert(i, rel("on_top_of"), i - 1));
  EXPECT_EQ(grows.triplet_count(), 99u);
  EXPECT_EQ(compiled("on_top_of(?x, ?y), on_top_of(?y, ?z)").count(grows), 98u);
  EXPECT_EQ(grows.refused(), 0u);
}

// The service's use: one graph, synced with the state and given each
// cycle's changes, is the graph of the state every cycle.
TEST(FastConditions, SyncAndApplyFollowTheEngine) {
  test::Cell cell;
  const auto lay = [](double cube_1_x, bool with_cone) {
    std::vector<test::Obj> objs = {test::gripper("gripper_1", 0.1, 0.0, 0.4, false),
                                   test::cube("cube_1", cube_1_x, 0.0, 0.075), test::cube("cube_2", 0.1, 0.0, 0.025)};
    if (with_cone) objs.push_back(test::cone("cone_1", 0.4, 0.0, 0.03));
    return objs;
  };
  cell.step(lay(0.1, true));
  Graph kept = Graph::of(cell.state());
  kept.reserve(16, 128);
  const Words w;
  const std::vector<std::pair<std::vector<test::Obj>, std::vector<std::string>>> frames = {
      {lay(0.1, true), {}}, {lay(0.5, true), {}}, {lay(0.1, false), {"cone_1"}}, {lay(0.1, true), {}},
      {lay(0.6, true), {}}, {lay(0.1, true), {}}};
  bool objects_moved = false, triplets_changed = false;
  for (const auto& [objs, leaving] : frames) {
    const StepResult r = cell.step(objs, leaving);
    objects_moved = kept.sync_objects(cell.state()) || objects_moved;
    kept.apply(r.added, r.removed);
    triplets_changed = triplets_changed || !r.added.empty() || !r.removed.empty();
    expect_same(kept, Graph::of(cell.state()), w);
  }
  EXPECT_TRUE(objects_moved) << "cone_1 left and came back";
  EXPECT_TRUE(triplets_changed);
  EXPECT_EQ(kept.refused(), 0u);
}

TEST(FastConditions, GroundChecksAndJoins) {
  Graph g(thesis());
  for (const char* id : {"cube_1", "cube_2", "cube_3"}) g.add_object(id, type("cube"));
  g.add_object("gripper_1", type("gripper"));
  g.add("cube_1", rel("on_top_of"), "cube_2");
  g.add("cube_2", rel("on_top_of"), "cube_3");
  g.add("gripper_1", rel("holding"), "cube_3");
  EXPECT_TRUE(compiled("on_top_of(cube_1, cube_2)").holds(g));
  EXPECT_FALSE(compiled("on_top_of(cube_2, cube_1)").holds(g));
  EXPECT_FALSE(compiled("on_top_of(cube_1, cube_9)").holds(g)) << "an id the graph does not hold";
  EXPECT_TRUE(compiled("not on_top_of(cube_9, _)").holds(g));
  EXPECT_EQ(compiled("on_top_of(?x:cube, ?y), on_top_of(?y, ?z), not holding(_, ?x)").count(g), 1u);
  EXPECT_EQ(compiled("on_top_of(?x, _)").count(g), 2u) << "a wildcard binds nothing: each ?x once";
  EXPECT_EQ(compiled("forall ?c:cube (exists ?d (on_top_of(?c, ?d)))").holds(g), false);
  EXPECT_EQ(compiled("forall ?c:cube (on_top_of(?c, _) or holding(_, ?c))").holds(g), true);
  g.remove_object(*g.find("gripper_1"));
  EXPECT_FALSE(compiled("holding(_, cube_3)").holds(g)) << "its triplets left with it";
  EXPECT_EQ(compiled("on_top_of(?x:cube, ?y), on_top_of(?y, ?z), not holding(_, ?x)").count(g), 1u);
}

// ---- Watches ----------------------------------------------------------------

TEST(Watches, AddNamesCapacityAndRemove) {
  WatchSet set(thesis(), 2);
  EXPECT_EQ(set.capacity(), 2u);
  const auto a = set.add("stacked", parse_ok("on_top_of(cube_1, cube_2)"));
  ASSERT_TRUE(a);
  const auto taken = set.add("stacked", parse_ok("held(cube_1)"));
  ASSERT_FALSE(taken);
  EXPECT_NE(taken.error().message.find("a watch named 'stacked' is already set"), std::string::npos);
  EXPECT_FALSE(set.add("", parse_ok("held(cube_1)")));
  const auto b = set.add("held", parse_ok("held(cube_1)"));
  ASSERT_TRUE(b);
  const auto full = set.add("third", parse_ok("held(cube_2)"));
  ASSERT_FALSE(full);
  EXPECT_NE(full.error().message.find("the watch set is full (2 watches)"), std::string::npos) << full.error().message;
  EXPECT_EQ(set.refused(), 1u);
  EXPECT_EQ(set.size(), 2u);
  EXPECT_EQ(set.name(*b), "held");
  EXPECT_EQ(set.condition(*a).text, "on_top_of(cube_1, cube_2)");
  EXPECT_EQ(std::vector<std::uint32_t>(set.ids().begin(), set.ids().end()), (std::vector<std::uint32_t>{*a, *b}));
  EXPECT_EQ(set.find("held"), std::optional<std::uint32_t>(*b));
  EXPECT_TRUE(set.remove(*a));
  EXPECT_FALSE(set.remove(*a));
  EXPECT_EQ(set.size(), 1u);
  EXPECT_TRUE(set.add("third", parse_ok("held(cube_2)"))) << "room again";
}

TEST(Watches, UpdateEvaluatesWhatAChangeTouchesAndSaysWhatFlipped) {
  Graph g(thesis());
  for (const char* id : {"cube_1", "cube_2"}) g.add_object(id, type("cube"));
  g.add_object("gripper_1", type("gripper"));
  WatchSet set(thesis(), 8);
  const std::uint32_t stacked = *set.add("stacked", parse_ok("on_top_of(cube_1, cube_2)"));
  const std::uint32_t free_hand = *set.add("free", parse_ok("not holding(gripper_1, _)"));
  const std::uint32_t all_up = *set.add("up", parse_ok("forall ?c:cube (upright(?c))"));
  const RelationId on = rel("on_top_of"), holding = rel("holding"), upright = rel("upright");

  // First update: every new watch, each with its truth.
  EXPECT_EQ(set.update(g, {}, false), 3u);
  ASSERT_EQ(set.flips().size(), 3u);
  EXPECT_FALSE(set.flips()[0].holds);
  EXPECT_TRUE(set.flips()[1].holds);
  EXPECT_FALSE(set.flips()[2].holds);
  EXPECT_TRUE(set.evaluated(stacked));

  g.add("cube_1", on, "cube_2");
  EXPECT_EQ(set.update(g, std::vector<RelationId>{on}, false), 1u) << "only the watch on on_top_of";
  ASSERT_EQ(set.flips().size(), 1u);
  EXPECT_EQ(set.flips()[0].watch, stacked);
  EXPECT_TRUE(set.flips()[0].holds);
  EXPECT_TRUE(set.holds(stacked));

  g.add("cube_1", upright, "cube_1");
  EXPECT_EQ(set.update(g, std::vector<RelationId>{upright, on}, false), 2u);
  EXPECT_TRUE(set.flips().empty()) << "evaluated, and nothing flipped";

  g.add("cube_2", upright, "cube_2");
  g.add("gripper_1", holding, "cube_1");
  EXPECT_EQ(set.update(g, std::vector<RelationId>{upright, holding}, false), 2u);
  ASSERT_EQ(set.flips().size(), 2u);
  EXPECT_TRUE(set.holds(all_up));
  EXPECT_FALSE(set.holds(free_hand));

  // A cube comes, not upright: the forall flips though no relation changed.
  g.add_object("cube_3", type("cube"));
  EXPECT_EQ(set.update(g, {}, true), 3u);
  ASSERT_EQ(set.flips().size(), 1u);
  EXPECT_EQ(set.flips()[0].watch, all_up);
  EXPECT_FALSE(set.flips()[0].holds);

  // It leaves: the forall flips back; the last update's flips are its own.
  g.remove_object(*g.find("cube_3"));
  EXPECT_EQ(set.update(g, {}, true), 3u);
  ASSERT_EQ(set.flips().size(), 1u);
  EXPECT_EQ(set.flips()[0].watch, all_up);
  EXPECT_TRUE(set.holds(all_up));
}

// Told the changed triplets, a set evaluates only the watches with an atom
// that reads one: by relation, and by id where the atom names ids.
TEST(Watches, UpdateByTripletsEvaluatesOnlyTheAtomsThatReadThem) {
  Graph g(thesis());
  for (const char* id : {"cube_1", "cube_2", "cube_3"}) g.add_object(id, type("cube"));
  g.add_object("gripper_1", type("gripper"));
  WatchSet set(thesis(), 8);
  const std::uint32_t one_two = *set.add("one_two", parse_ok("on_top_of(cube_1, cube_2)"));
  const std::uint32_t on_two = *set.add("on_two", parse_ok("exists ?x (on_top_of(?x, cube_2))"));
  const std::uint32_t any_on = *set.add("any", parse_ok("on_top_of(_, _)"));
  const std::uint32_t up = *set.add("up", parse_ok("upright(cube_3)"));
  const std::uint32_t ghost = *set.add("ghost", parse_ok("on_top_of(cube_9, cube_2)"));
  EXPECT_EQ(set.update(g, std::span<const Triplet>{}, std::span<const Triplet>{}, false), 5u) << "all new";
  const auto triplet = [&](const char* s, const char* r, const char* o) {
    return Triplet{ObjectIndex(*g.find(s)), rel(r), ObjectIndex(*g.find(o))};
  };
  const auto ids_of = [&] {
    std::set<std::uint32_t> out;
    for (const WatchFlip& f : set.flips()) out.insert(f.watch);
    return out;
  };
  // cube_3 on cube_1: only the watch on any on_top_of reads it.
  g.add("cube_3", rel("on_top_of"), "cube_1");
  std::vector<Triplet> added = {triplet("cube_3", "on_top_of", "cube_1")};
  EXPECT_EQ(set.update(g, added, {}, false), 1u);
  EXPECT_EQ(ids_of(), std::set<std::uint32_t>{any_on});
  // cube_1 on cube_2: the ground watch, the one on cube_2, the any; not cube_3's.
  g.add("cube_1", rel("on_top_of"), "cube_2");
  added = {triplet("cube_1", "on_top_of", "cube_2")};
  EXPECT_EQ(set.update(g, added, {}, false), 3u);
  EXPECT_EQ(ids_of(), (std::set<std::uint32_t>{one_two, on_two})) << "any held already";
  // An attribute: (cube_3, upright, cube_3).
  g.add("cube_3", rel("upright"), "cube_3");
  added = {triplet("cube_3", "upright", "cube_3")};
  EXPECT_EQ(set.update(g, added, {}, false), 1u);
  EXPECT_EQ(ids_of(), std::set<std::uint32_t>{up});
  // Removed triplets count as much as added ones.
  const std::vector<Triplet> removed = {triplet("cube_1", "on_top_of", "cube_2")};
  g.remove(*g.find("cube_1"), rel("on_top_of"), *g.find("cube_2"));
  EXPECT_EQ(set.update(g, {}, removed, false), 3u);
  EXPECT_EQ(ids_of(), (std::set<std::uint32_t>{one_two, on_two}));
  // cube_9 comes: objects changed, everything is evaluated, its id now read.
  g.add_object("cube_9", type("cube"));
  g.add("cube_9", rel("on_top_of"), "cube_2");
  EXPECT_EQ(set.update(g, {}, {}, true), 5u);
  EXPECT_EQ(ids_of(), (std::set<std::uint32_t>{on_two, ghost}));
  g.remove(*g.find("cube_9"), rel("on_top_of"), *g.find("cube_2"));
  EXPECT_EQ(set.update(g, {}, std::vector<Triplet>{triplet("cube_9", "on_top_of", "cube_2")}, false), 3u);
  EXPECT_EQ(ids_of(), (std::set<std::uint32_t>{on_two, ghost}));
  EXPECT_FALSE(set.holds(ghost));
}

}  // namespace
}  // namespace sg::cond
