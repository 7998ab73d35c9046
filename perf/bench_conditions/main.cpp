// bench-conditions: what the condition fast path costs (docs/PERFORMANCE.md
// "Conditions"), against the targets of docs/CONDITIONS.md "The fast path":
//   1. a ground check (compiled Evaluator::holds), p50;
//   2. a three-variable query over a 100-object synthetic cell, p99;
//   3. WatchSet::update of 100 watches after each cycle of a thesis-size cell
//      (4 objects and a gripper picking and placing), beside that cycle's
//      step(), measured in the same loop: the ratio.
// The cells are sg-perf's synthetic cells (perf/sg_perf/synthetic_cell.hpp),
// seeded. A harness that prints figures; not a test.
//
//   bench-conditions [--cycles N] [--seed S] [--query-watches Q]
// Q of the 100 watches have free variables (16 by default), the others are
// ground: the thesis actions' conditions with their parameters bound.

#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sg/cell_config.hpp"
#include "sg/cell_model.hpp"
#include "sg/conditions/evaluate.hpp"
#include "sg/conditions/evaluator.hpp"
#include "sg/conditions/watch.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"
#include "synthetic_cell.hpp"

namespace {

using namespace sg;

std::int64_t now_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

struct Figures {
  double p50 = 0, p99 = 0, max = 0, mean = 0;
  std::size_t n = 0;
};

// The mean of `v` without its top 0.1 % (preemptions on a shared machine),
// less `floor` (what an empty timed interval costs).
double trimmed_mean(std::vector<double> v, double floor) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  v.resize(std::max<std::size_t>(1, v.size() - v.size() / 1000));
  double sum = 0;
  for (const double x : v) sum += std::max(0.0, x - floor);
  return sum / static_cast<double>(v.size());
}

double timer_floor_us = 0;

Figures figures(std::vector<double> v) {
  Figures f;
  if (v.empty()) return f;
  std::sort(v.begin(), v.end());
  f.n = v.size();
  f.p50 = v[v.size() / 2];
  f.p99 = v[std::min(v.size() - 1, v.size() * 99 / 100)];
  f.max = v.back();
  double sum = 0;
  for (const double x : v) sum += x;
  f.mean = sum / static_cast<double>(v.size());
  return f;
}

void print(const char* what, const Figures& f, const char* unit) {
  std::printf("  %-44s p50 %9.3f  p99 %9.3f  max %10.3f  mean %9.3f %s  (n=%zu)\n", what, f.p50, f.p99, f.max, f.mean,
              unit, f.n);
}

// A synthetic cell, built and stepped.
struct Scene {
  std::unique_ptr<CellModel> model;
  std::unique_ptr<SceneState> state;
  std::unique_ptr<perf::SyntheticCell> cell;
  std::int64_t t = 0;

  static Scene make(const perf::SceneOptions& options) {
    Expected<std::string> text = perf::synthetic_cell_config(options);
    if (!text) throw std::runtime_error(text.error().message);
    Expected<CellConfig> config = parse_cell_config(*text, "bench-conditions-cell.toml");
    if (!config) throw std::runtime_error(config.error().message);
    const std::filesystem::path dirs[] = {default_plugin_dir_for(std::filesystem::read_symlink("/proc/self/exe"))};
    Expected<CellModel> built = CellModel::build(*config, dirs);
    if (!built) throw std::runtime_error(built.error().message);
    Scene s;
    s.model = std::make_unique<CellModel>(std::move(*built));
    s.state = std::make_unique<SceneState>(*s.model);
    const CellModel& m = *s.model;
    s.cell = std::make_unique<perf::SyntheticCell>(options, m.type(*m.find_type("cube")).dims[2],
                                                   m.type(*m.find_type("cone")).dims[1]);
    return s;
  }
  StepResult step() noexcept {
    const PoseFrame frame = cell->next_frame(t);
    t += 10'000'000;
    return sg::step(*state, frame);
  }
};

cond::Condition parse(const std::string& text, const CellModel& model) {
  cond::Problem p;
  auto c = cond::parse_condition(text, model, &p);
  if (!c) throw std::runtime_error(cond::describe(p, text, "bench-conditions"));
  return std::move(*c);
}

cond::Evaluator compile(const std::string& text, const CellModel& model) {
  auto e = cond::Evaluator::compile(parse(text, model));
  if (!e) throw std::runtime_error(e.error().message);
  return std::move(*e);
}

// 100 watches over the thesis-size cell's ids: `queries` of them with free
// variables (six queries, by turns), the rest ground: the thesis actions'
// pre- and postconditions with their parameters bound, and checks of one
// object.
std::vector<std::string> hundred_watches(std::uint32_t queries) {
  const char* objects[] = {"cube_1", "cube_2", "cube_3", "cone_1"};
  std::vector<std::string> ground;
  for (const std::string a : objects) {
    ground.push_back("graspable(" + a + "), not holding(gripper_1, _)");  // pick's pre
    ground.push_back("holding(gripper_1, " + a + "), held(" + a + ")");    // pick's post
    ground.push_back("upright(" + a + ") or on_a_side(" + a + ")");
  }
  for (const std::string a : objects) {
    for (const std::string b : objects) {
      if (a == b) continue;
      ground.push_back("on_top_of(" + a + ", " + b + ")");
      ground.push_back("holding(gripper_1, " + a + "), not on_top_of(" + a + ", " + b + "), not exists ?z (on_top_of(?z, " +
                       b + "))");  // stack's pre
      ground.push_back("open(gripper_1), on_top_of(" + a + ", " + b + "), stacked(" + a + "), blocked(" + b +
                       "), not holding(gripper_1, " + a + ")");  // stack's post
      ground.push_back("holding(gripper_1, " + a + "), on_top_of(" + a + ", " + b + ")");  // unstack's pre
      ground.push_back("holding(gripper_1, " + a + "), not on_top_of(" + a + ", " + b + ")");  // unstack's post
      ground.push_back("close_to(" + a + ", " + b + "), not on_top_of(" + a + ", " + b + ")");
      ground.push_back("on_top_of(" + a + ", " + b + "), graspable(" + a + "), not held(" + b + ")");
    }
  }
  const char* with_variables[] = {"on_top_of(?x:cube, ?y), on_top_of(?y, ?z), not holding(_, ?x)",
                                  "forall ?c:cube (upright(?c))",
                                  "exists ?y:cube (on_top_of(?y, ?x:cube))",
                                  "holding(?g:gripper, ?x), not exists ?z (on_top_of(?x, ?z))",
                                  "graspable(?x), not held(?x)",
                                  "close_to(?a, ?b), not on_top_of(?a, ?b)"};
  std::vector<std::string> out;
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(queries, 100); ++i) {
    out.emplace_back(with_variables[i % std::size(with_variables)]);
  }
  for (std::size_t i = 0; out.size() < 100; ++i) out.push_back(ground[i % ground.size()]);
  return out;
}

// The relations a cycle changed, each once, into `out`: how many.
std::size_t changed_relations(const StepResult& r, std::array<RelationId, 64>& out) noexcept {
  std::size_t n = 0;
  for (const auto& list : {r.added, r.removed}) {
    for (const Triplet& t : list) {
      const auto end = out.begin() + static_cast<std::ptrdiff_t>(n);
      if (std::find(out.begin(), end, t.relation) == end && n < out.size()) out[n++] = t.relation;
    }
  }
  return n;
}

void ground_checks(std::uint32_t cycles, std::uint64_t seed) {
  perf::SceneOptions o;
  o.objects = 4;
  o.seed = seed;
  Scene s = Scene::make(o);
  for (int i = 0; i < 200; ++i) s.step();
  cond::Graph g = cond::Graph::of(*s.state);
  g.reserve(64, s.state->triplets().capacity());
  // A stacking the scene makes (the first on_top_of in the graph now), and
  // a conjunction with a negation.
  std::string stacked = "on_top_of(cube_1, cube_2)";
  const RelationId on = *s.model->find_relation("on_top_of");
  for (const std::uint32_t a : g.objects()) {
    for (const std::uint32_t b : g.objects()) {
      if (g.holds(on, a, b)) stacked = "on_top_of(" + std::string(g.id(a)) + ", " + std::string(g.id(b)) + ")";
    }
  }
  const std::string texts[] = {stacked, "holding(gripper_1, cube_1), not held(cube_2)"};
  std::printf("ground checks, thesis-size cell (4 objects, 1 gripper), Evaluator::holds, per call "
              "(batches of 64 timed together):\n");
  for (const std::string& text : texts) {
    cond::Evaluator e = compile(text, *s.model);
    std::vector<double> ns;
    ns.reserve(cycles);
    std::uint64_t held = 0;
    for (std::uint32_t k = 0; k < cycles; ++k) {
      if (k % 16 == 0) {  // the scene moves on: the answers change
        const StepResult r = s.step();
        g.sync_objects(*s.state);
        g.apply(r.added, r.removed);
      }
      const std::int64_t t0 = now_ns();
      for (int i = 0; i < 64; ++i) held += e.holds(g) ? 1 : 0;
      ns.push_back(static_cast<double>(now_ns() - t0) / 64.0);
    }
    print(text.c_str(), figures(std::move(ns)), "ns");
    std::printf("  %-44s held in %.0f %% of the calls\n", "", 100.0 * static_cast<double>(held) / (64.0 * cycles));
  }
}

void query_over_100(std::uint32_t cycles, std::uint64_t seed) {
  perf::SceneOptions o;
  o.objects = 100;
  o.close_to_m = 0.05;
  o.seed = seed;
  Scene s = Scene::make(o);
  for (int i = 0; i < 300; ++i) s.step();
  cond::Graph g = cond::Graph::of(*s.state);
  g.reserve(256, s.state->triplets().capacity());
  std::printf("\nthree-variable queries, synthetic cell of 100 objects and %u grippers (seed %llu): %zu triplets",
              s.cell->gripper_count(), static_cast<unsigned long long>(seed), g.triplet_count());
  for (const char* r : {"on_top_of", "close_to", "holding"}) {
    std::printf(", %s %u", r, g.count(*s.model->find_relation(r)));
  }
  std::printf("\n");
  const std::string texts[] = {"on_top_of(?x:cube, ?y), on_top_of(?y, ?z), not holding(_, ?x)",
                               "close_to(?a, ?b), on_top_of(?a, ?c), not on_top_of(_, ?a)"};
  for (const std::string& text : texts) {
    cond::Evaluator e = compile(text, *s.model);
    std::vector<double> holds_ns, count_ns;
    holds_ns.reserve(cycles);
    count_ns.reserve(cycles);
    std::uint64_t bindings = 0;
    for (std::uint32_t k = 0; k < cycles; ++k) {
      const StepResult r = s.step();
      g.sync_objects(*s.state);
      g.apply(r.added, r.removed);
      std::int64_t t0 = now_ns();
      const bool h = e.holds(g);
      holds_ns.push_back(static_cast<double>(now_ns() - t0) * 1e-3);
      t0 = now_ns();
      bindings += e.count(g);
      count_ns.push_back(static_cast<double>(now_ns() - t0) * 1e-3);
      if (!h && bindings == 0 && k == 0) std::printf("  (does not hold at first)\n");
    }
    std::printf("  %s\n", text.c_str());
    print("holds()", figures(std::move(holds_ns)), "us");
    print("count() of every binding", figures(std::move(count_ns)), "us");
    std::printf("  %-44s %.1f bindings on average\n", "", static_cast<double>(bindings) / cycles);
    // The explaining path, for comparison.
    const cond::Condition c = parse(text, *s.model);
    const std::int64_t t0 = now_ns();
    const cond::Answer a = cond::evaluate(c, g, 16);
    std::printf("  %-44s %.1f ms once (binding_count %llu)\n", "evaluate() (enumerating, explaining)",
                static_cast<double>(now_ns() - t0) * 1e-6, static_cast<unsigned long long>(a.binding_count));
  }
}

void watches_beside_step(std::uint32_t cycles, std::uint64_t seed, std::uint32_t queries) {
  perf::SceneOptions o;
  o.objects = 4;
  o.seed = seed;
  Scene s = Scene::make(o);
  cond::Graph g(*s.model);
  g.reserve(64, s.state->triplets().capacity());
  // The same 100 watches twice: told the changed relations, and told the
  // changed triplets.
  cond::WatchSet by_relation(*s.model, 128), by_triplet(*s.model, 128);
  const std::vector<std::string> texts = hundred_watches(queries);
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (!by_relation.add("w" + std::to_string(i), parse(texts[i], *s.model)) ||
        !by_triplet.add("w" + std::to_string(i), parse(texts[i], *s.model))) {
      throw std::runtime_error("watch refused");
    }
  }
  std::array<RelationId, 64> changed{};
  struct Series {
    std::vector<double> all, changed;
    double sum = 0;
    std::uint64_t evaluated = 0;
  };
  Series step_s, graph_s, relation_s, triplet_s;
  std::uint64_t changed_cycles = 0, flipped = 0, disagreed = 0, triplets_changed = 0;
  for (std::uint32_t k = 0; k < cycles + 500; ++k) {
    const bool measured = k >= 500;  // after a warm-up
    const PoseFrame frame = s.cell->next_frame(s.t);
    s.t += 10'000'000;
    const std::int64_t t0 = now_ns();
    const StepResult r = sg::step(*s.state, frame);
    const std::int64_t t1 = now_ns();
    const bool objects = g.sync_objects(*s.state);
    g.apply(r.added, r.removed);
    const std::size_t n = changed_relations(r, changed);
    const std::int64_t t2 = now_ns();
    const std::size_t e = by_relation.update(g, std::span(changed.data(), n), objects);
    const std::int64_t t3 = now_ns();
    const std::size_t et = by_triplet.update(g, r.added, r.removed, objects);
    const std::int64_t t4 = now_ns();
    if (by_relation.flips().size() != by_triplet.flips().size()) ++disagreed;
    if (!measured) continue;
    const bool change = n > 0 || objects;
    const auto record = [change](Series& x, std::int64_t ns, std::size_t evaluated) {
      const double us = static_cast<double>(ns) * 1e-3;
      x.all.push_back(us);
      x.sum += static_cast<double>(ns);
      x.evaluated += evaluated;
      if (change) x.changed.push_back(us);
    };
    record(step_s, t1 - t0, 0);
    record(graph_s, t2 - t1, 0);
    record(relation_s, t3 - t2, e);
    record(triplet_s, t4 - t3, et);
    flipped += by_relation.flips().size();
    changed_cycles += change ? 1 : 0;
    triplets_changed += r.added.size() + r.removed.size();
  }
  std::printf("\n100 watches (%u with free variables) beside step(), thesis-size cell (4 objects, 1 gripper picking "
              "and placing), %u cycles, %llu of them changed the graph (%.1f %%), %llu flips:\n",
              queries, cycles, static_cast<unsigned long long>(changed_cycles), 100.0 * static_cast<double>(changed_cycles) / cycles,
              static_cast<unsigned long long>(flipped));
  print("step()", figures(step_s.all), "us");
  print("step(), changing cycles", figures(step_s.changed), "us");
  print("Graph::sync_objects + apply", figures(graph_s.all), "us");
  print("update(relations), every cycle", figures(relation_s.all), "us");
  print("update(relations), changing cycles", figures(relation_s.changed), "us");
  print("update(triplets), every cycle", figures(triplet_s.all), "us");
  print("update(triplets), changing cycles", figures(triplet_s.changed), "us");
  const double per = changed_cycles != 0 ? static_cast<double>(changed_cycles) : 1.0;
  std::printf("  per changing cycle: %.1f triplets changed; watches evaluated: %.1f told relations, %.1f told triplets%s\n",
              static_cast<double>(triplets_changed) / per, static_cast<double>(relation_s.evaluated) / per, static_cast<double>(triplet_s.evaluated) / per,
              disagreed != 0 ? "  (THE TWO DISAGREED)" : "");
  std::printf("  cost / step(), mean over all cycles:    upkeep %.2f %%, update(relations) %.2f %%, "
              "update(triplets) %.2f %%\n",
              100.0 * graph_s.sum / step_s.sum, 100.0 * relation_s.sum / step_s.sum, 100.0 * triplet_s.sum / step_s.sum);
  const double step_mean = trimmed_mean(step_s.all, timer_floor_us);
  std::printf("  the same, top 0.1 %% of each series cut, the empty interval taken off each sample:\n"
              "                                          upkeep %.2f %%, update(relations) %.2f %%, "
              "update(triplets) %.2f %%  (step() %.3f us)\n",
              100.0 * trimmed_mean(graph_s.all, timer_floor_us) / step_mean,
              100.0 * trimmed_mean(relation_s.all, timer_floor_us) / step_mean,
              100.0 * trimmed_mean(triplet_s.all, timer_floor_us) / step_mean, step_mean);
  const double step_p50 = figures(step_s.changed).p50;
  std::printf("  p50 / step() p50, changing cycles:      upkeep %.2f %%, update(relations) %.2f %%, "
              "update(triplets) %.2f %%\n",
              100.0 * figures(graph_s.changed).p50 / step_p50, 100.0 * figures(relation_s.changed).p50 / step_p50,
              100.0 * figures(triplet_s.changed).p50 / step_p50);
}

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t cycles = 20'000;
  std::uint64_t seed = 1;
  std::uint32_t queries = 16;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--cycles" || a == "--seed" || a == "--query-watches") && i + 1 < argc) {
      char* end = nullptr;
      const unsigned long long v = std::strtoull(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || (v == 0 && a != "--query-watches")) {
        (void)std::fprintf(stderr, "bench-conditions: %s takes a positive number, not '%s'\n", a.c_str(), argv[i]);
        return 2;
      }
      if (a == "--cycles") {
        cycles = static_cast<std::uint32_t>(std::min<unsigned long long>(v, 10'000'000));
      } else if (a == "--seed") {
        seed = v;
      } else {
        queries = static_cast<std::uint32_t>(std::min<unsigned long long>(v, 100));
      }
    } else {
      (void)std::fprintf(stderr, "usage: bench-conditions [--cycles N] [--seed S] [--query-watches Q]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  try {
    std::printf("bench-conditions, build %s, %u cycles, seed %llu\n", SG_BENCH_BUILD_TYPE, cycles,
                static_cast<unsigned long long>(seed));
    // What a timed interval costs with nothing in it (two clock reads).
    std::vector<double> empty;
    for (int i = 0; i < 10'000; ++i) {
      const std::int64_t t0 = now_ns();
      empty.push_back(static_cast<double>(now_ns() - t0));
    }
    timer_floor_us = figures(empty).p50 * 1e-3;
    std::printf("an empty timed interval: p50 %.0f ns (in every figure below but the batched ground checks)\n\n",
                figures(std::move(empty)).p50);
    ground_checks(cycles, seed);
    query_over_100(cycles / 4, seed);
    watches_beside_step(cycles, seed, queries);
  } catch (const std::exception& e) {
    (void)std::fprintf(stderr, "bench-conditions: %s\n", e.what());
    return 1;
  }
  return 0;
}
