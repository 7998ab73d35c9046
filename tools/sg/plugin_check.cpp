// sg-plugin-check (run as `sg plugin-check`): the conformance check of one
// plugin. Loads it through the real loader, creates an instance through a
// real CellModel, then in a forked child drives evaluate over generated
// scenes of every shape with the host services of a real SceneState, and
// reports allocations per call, determinism, time per call, errors and
// crashes. Not real-time code: it measures real-time code.
//
// A separate executable, because it links the allocation probe
// (tools/alloc_probe), which replaces malloc and operator new for the whole
// executable: that belongs in a test harness (as sg-perf), not in `sg`,
// whose live tools run Cyclone DDS threads. `sg plugin-check` execs this.

#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <variant>
#include <vector>

#include "alloc_probe.hpp"
#include "sg/cell_model.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/number_text.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A signal's description: glibc's sigdescr_np is strsignal without its
// shared static buffer.
const char* signal_text(int sig) {
  const char* text = sigdescr_np(sig);
  return text != nullptr ? text : "unknown signal";
}

constexpr const char* kDescription = R"(Loads a plugin through sg's loader and checks it against the plugin contract
(docs/PLUGINS.md "Checking a plugin"): ABI, descriptor, parameters, then, in a
child process, evaluate over generated objects of every shape and poses
(scattered, stacked and touching, tilted, on a side, upside down, coincident,
grazing, far apart, extreme, spaced in a row): zero allocations per call, the
same answer for the same input, no error status, no crash; explain, if the
plugin has one, answering as evaluate does, well-formed, without allocation;
for a predicate, every pair it holds for within the reach it declared (the
engine pairs no objects farther apart); time per call is reported.
text: the descriptor, then one 'PASS name: detail' or 'FAIL name: detail'
line per check and 'PASS|FAIL PATH.so'; json: one object (abi_version,
parameters, checks[] with name, pass, detail and the figures, input for a
failure).)";

constexpr const char* kExitStatus = "Exit status: 0 every check passed, 1 a check failed, 2 a bad command line.";

struct Options {
  fs::path plugin;
  std::optional<std::string> params;
  std::string params_inner;  // the inline table's keys, without the braces
  std::optional<fs::path> config;
  std::string plugin_name;
  std::uint64_t calls = 20000;
  std::uint64_t seed = 1;
  bool json = false;
};

// ---------------------------------------------------------------- shared report

// A copy of one view, to report the input of a failed or crashing call.
struct ViewCopy {
  char id[64];
  char type[64];
  std::uint32_t shape;
  double dims[3];
  double position[3];
  double rotation[9];
  std::int32_t closed;
};

struct CallInput {
  std::uint32_t scene;        // scene number
  char scene_kind[24];        // "stacked", ...
  std::int32_t relation;      // index into the plugin's relations, -1: in step()
  sg_mode mode;
  std::int32_t has_object;
  ViewCopy subject;
  ViewCopy object;
};

// Lives in MAP_SHARED memory: written by the child, read by the parent
// (also after the child died of a signal).
struct Shared {
  std::int32_t finished;        // the child reached the end
  std::int32_t canary_ok;
  std::uint64_t calls;
  std::uint64_t scenes;
  std::uint64_t allocations;
  std::uint64_t calls_allocating;
  std::uint64_t max_allocations_per_call;
  std::uint64_t errors;
  std::int32_t first_error_status;
  std::uint64_t invalid;
  std::int32_t first_invalid_value;
  std::uint64_t nondeterministic;   // the second of two identical calls differed
  std::int32_t nondet_a, nondet_b;
  std::uint64_t replayed, replay_mismatches;
  std::uint64_t engine_plugin_errors;
  double p50_us, p99_us, max_us;
  CallInput current;
  CallInput first_alloc, first_error, first_invalid, first_nondet, first_replay_mismatch;
  // explain, when the plugin has one: each call made twice after evaluate's.
  std::uint64_t explain_calls;
  std::uint64_t explain_allocating, explain_max_allocations;
  std::uint64_t explain_mismatches;  // its answer differs from evaluate's
  std::int32_t explain_mismatch_evaluate, explain_mismatch_explain;
  std::uint64_t explain_malformed;   // the explanation breaks a rule of sg_explanation
  char explain_problem[160];         // the first one, in words
  std::uint64_t explain_nondeterministic;
  CallInput first_explain_alloc, first_explain_mismatch, first_explain_malformed, first_explain_nondet;
  // reach, for predicates: pairs that hold, and those of them farther apart
  // (surface distance) than the reach the relation declared.
  std::uint64_t reach_holding_pairs;
  std::uint64_t reach_violations;
  double reach_first_distance, reach_first_declared;
  double reach_max_distance;  // the farthest pair that held
  CallInput first_reach_violation;
};

void copy_view(const sg_object_view& v, ViewCopy& out) noexcept {
  // Fixed buffers (the child may not allocate): a longer id is cut short here.
  (void)std::snprintf(out.id, sizeof out.id, "%s", v.id != nullptr ? v.id : "");
  (void)std::snprintf(out.type, sizeof out.type, "%s", v.type != nullptr ? v.type : "");
  out.shape = v.shape;
  std::memcpy(out.dims, v.dims, sizeof out.dims);
  std::memcpy(out.position, v.position, sizeof out.position);
  std::memcpy(out.rotation, v.rotation, sizeof out.rotation);
  out.closed = v.closed;
}

// ---------------------------------------------------------------- generated scenes

using Quat = std::array<double, 4>;  // x, y, z, w

Quat axis_angle(double ax, double ay, double az, double angle) {
  const double n = std::sqrt(ax * ax + ay * ay + az * az);
  const double s = std::sin(angle / 2) / n;
  return {ax * s, ay * s, az * s, std::cos(angle / 2)};
}
Quat mul(const Quat& a, const Quat& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1], a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3], a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

double height_of(const sg::ObjectType& t) {
  switch (t.shape) {
    case SG_SHAPE_BOX: return t.dims[2];
    case SG_SHAPE_CYLINDER:
    case SG_SHAPE_CONE: return t.dims[1];
    case SG_SHAPE_SPHERE: return 2 * t.dims[0];
    default: return 0;
  }
}

// Half its extent along world x when upright (a tool point has none).
double half_width_of(const sg::ObjectType& t) {
  switch (t.shape) {
    case SG_SHAPE_BOX: return t.dims[0] / 2;
    case SG_SHAPE_CYLINDER:
    case SG_SHAPE_CONE:
    case SG_SHAPE_SPHERE: return t.dims[0];
    default: return 0;
  }
}

struct GenObject {
  std::string id;
  std::string type;
  double height;
  double half_width;
};

const char* const kSceneKinds[] = {"scattered", "stacked", "tilted", "on_a_side", "upside_down",
                                   "coincident", "grazing", "far_apart", "extreme", "spaced"};
constexpr std::size_t kSceneKindCount = sizeof kSceneKinds / sizeof kSceneKinds[0];

// Poses of every object for scene kind `kind`.
void generate_scene(std::size_t kind, std::mt19937_64& rng, const std::vector<GenObject>& objects,
                    std::vector<sg::PoseSample>& out) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const double pi = 3.14159265358979323846;
  auto random_rotation = [&] {
    Quat q{g(rng), g(rng), g(rng), g(rng)};
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (double& c : q) c /= n;
    return q;
  };
  auto yaw = [&] { return axis_angle(0, 0, 1, pi * u(rng)); };
  out.clear();
  double stack_z = 0;  // top of the current stack
  double spaced_x = 0;  // centre of the last object of a spaced row
  std::array<double, 2> stack_xy{0, 0};
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const GenObject& o = objects[i];
    sg::PoseSample s{o.id, o.type, {0, 0, 0}, {0, 0, 0, 1}, static_cast<std::int8_t>(rng() % 2)};
    if (i % 2 == 0) {  // a new pair starts a stack on the table
      stack_xy = {0.3 * u(rng), 0.3 * u(rng)};
      stack_z = 0;
    }
    switch (kind) {
      case 0:  // scattered
        s.position = {0.3 * u(rng), 0.3 * u(rng), 0.15 + 0.15 * u(rng)};
        s.orientation = random_rotation();
        break;
      case 1:  // stacked: the second of each pair rests exactly on the first
      case 2:  // tilted
      case 3:  // on a side
      case 4: {  // upside down
        Quat q = yaw();
        if (kind == 2) q = mul(axis_angle(u(rng), u(rng), 0.0001, (5 + 55 * (u(rng) + 1) / 2) * pi / 180), q);
        if (kind == 3) q = mul(axis_angle(i % 4 < 2 ? 1 : 0, i % 4 < 2 ? 0 : 1, 0, pi / 2), q);
        if (kind == 4) q = mul(axis_angle(1, 0, 0, pi), q);
        s.orientation = q;
        s.position = {stack_xy[0], stack_xy[1], stack_z + o.height / 2};
        stack_z += o.height;
        break;
      }
      case 5:  // coincident: every object at one pose
        s.position = {0.01, -0.02, 0.05};
        s.orientation = {0, 0, 0, 1};
        break;
      case 6: {  // grazing: side by side with a gap of 0, 1e-9 or 1e-3 m
        const double gaps[] = {0.0, 1e-9, 1e-3};
        s.position = {0.2 * static_cast<double>(i) * 0.5 + gaps[i % 3], 0, o.height / 2};
        s.orientation = i % 2 ? Quat{0, 0, 0, 1} : yaw();
        break;
      }
      case 7:  // far apart
        s.position = {1e3 * u(rng), 1e3 * u(rng), 1e2 * (u(rng) + 1)};
        s.orientation = random_rotation();
        break;
      case 8:  // extreme: far from the origin, below the table, tiny offsets
        s.position = {1e5 + 1e-12 * static_cast<double>(i), -1e5, i % 2 ? -1e3 : 1e-12};
        s.orientation = random_rotation();
        break;
      default: {  // spaced: upright on the table in a row, gaps from 0.1 mm to 1 m (log-uniform)
        std::uniform_real_distribution<double> exponent(-4.0, 0.0);
        if (i > 0) spaced_x += objects[i - 1].half_width + std::pow(10.0, exponent(rng)) + o.half_width;
        s.position = {spaced_x, 0, o.height / 2};
        s.orientation = {0, 0, 0, 1};
        break;
      }
    }
    out.push_back(s);
  }
}

// ---------------------------------------------------------------- the child

struct Target {
  std::uint32_t plugin;                 // index in model.plugins()
  std::vector<std::uint32_t> relations; // plugin relation indices
  sg_plugin_kind kind;
};

std::uint64_t now_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // vDSO: no system call, no allocation
  return static_cast<std::uint64_t>(t.tv_sec) * 1000000000u + static_cast<std::uint64_t>(t.tv_nsec);
}

// What explain's buffers hold before each call: whatever field the plugin
// does not write breaks a rule (no NUL, a count past the bound, no names).
constexpr sg_explanation unwritten_explanation() noexcept {
  sg_explanation e{};
  e.measure_count = 0xA5A5A5A5u;
  e.reserved = 0xA5A5A5A5u;
  for (sg_measure& m : e.measures) {
    m = sg_measure{nullptr, static_cast<sg_unit>(0xA5A5A5A5u), static_cast<sg_param_kind>(0xA5A5A5A5u), -1e300,
                   -1e300, 0x5A5A5A5A};
  }
  for (char& c : e.text) c = 'Z';
  return e;
}
constexpr sg_explanation kUnwritten = unwritten_explanation();

// The child's work: steps generated scenes through a real SceneState and
// calls evaluate on every (relation, mode, object or pair) of each, writing
// what it finds into the shared results. Allocates only before its passes.
class Driver {
 public:
  Driver(const sg::CellModel& model, const Target& target, std::uint64_t calls_wanted, Shared& r)
      : target_(target),
        state_(model),
        plugin_(model.plugins()[target.plugin]),
        pairs_(target.kind == SG_KIND_PREDICATE),
        calls_wanted_(calls_wanted),
        r_(r) {
    reach_.assign(plugin_.descriptor().relation_count, 0.0);
    for (const sg::Relation& rel : model.relations()) {  // the reach the engine took (CellModel::take_reaches)
      if (rel.plugin == target.plugin) reach_[rel.plugin_relation] = rel.reach;
    }
    times_us_.reserve(calls_wanted + 4096);
    first_answers_.reserve(std::size_t{4096} * 4);
  }

  // Every kind of scene at least once, then on until the calls wanted are
  // made; then scene 0 replayed after everything moved away.
  void run(const std::vector<GenObject>& objects, std::uint64_t seed) {
    r_.canary_ok = sg::probe::canary() ? 1 : 0;
    std::mt19937_64 rng(seed);
    std::vector<sg::PoseSample> samples, first_scene;
    samples.reserve(objects.size());
    std::uint32_t scene = 0;
    for (; r_.calls < calls_wanted_ || scene < kSceneKindCount; ++scene) {
      const std::size_t kind = scene % kSceneKindCount;
      generate_scene(kind, rng, objects, samples);
      step_to(samples, scene, kSceneKinds[kind]);
      if (index_.empty()) {
        for (const GenObject& o : objects) {
          if (const auto i = state_.find_object(o.id)) index_.push_back(*i);
        }
        if (index_.empty()) break;
        pass(Pass::kWarmUp);  // first calls may touch cold code and data, as sgd's warm-up does
        first_scene = samples;
        pass(Pass::kRecordFirst);
      } else {
        pass(Pass::kMeasure);
      }
      r_.scenes = scene + 1;
    }
    if (!first_scene.empty()) replay(first_scene, scene);
    percentiles();
    r_.current.relation = -2;
    r_.finished = 1;
  }

 private:
  // kRecordFirst: measure and keep the answers; kReplay: compare with them.
  enum class Pass { kWarmUp, kMeasure, kRecordFirst, kReplay };

  void step_to(const std::vector<sg::PoseSample>& s, std::uint32_t scene, const char* kind) {
    r_.current.scene = scene;
    (void)std::snprintf(r_.current.scene_kind, sizeof r_.current.scene_kind, "%s", kind);
    r_.current.relation = -1;  // a crash now is in the engine's own step()
    const sg::StepResult res = sg::step(state_, sg::PoseFrame{t_ns_ += 10'000'000, std::span(s)});
    r_.engine_plugin_errors += res.stats.plugin_errors;
  }

  // The same poses must give the same answers, whatever came between.
  void replay(const std::vector<sg::PoseSample>& first_scene, std::uint32_t scene) {
    std::vector<sg::PoseSample> away = first_scene;
    for (sg::PoseSample& s : away) s.position[2] += 1000.0;
    step_to(away, scene, "moved_away");
    step_to(first_scene, 0, kSceneKinds[0]);
    pass(Pass::kReplay);
  }

  // One pass over every (relation, mode, object or pair) of the current scene.
  void pass(Pass how) {
    const auto n = static_cast<std::uint32_t>(index_.size());
    for (const sg_relation_index rel : target_.relations) {
      for (const sg_mode mode : {SG_MODE_CREATE, SG_MODE_DESTROY}) {
        for (std::uint32_t a = 0; a < n; ++a) {
          for (std::uint32_t b = 0; b < (pairs_ ? n : 1u); ++b) {
            if (pairs_ && a == b) continue;
            const sg_object_view& subject = state_.object(index_[a]).view;
            const sg_object_view* object = pairs_ ? &state_.object(index_[b]).view : nullptr;
            call(how, rel, mode, subject, object);
          }
        }
      }
    }
  }

  // One call, made twice in a row under the allocation probe, its first
  // timed; a crash in it leaves its input in r_.current.
  void call(Pass how, sg_relation_index rel, sg_mode mode, const sg_object_view& subject,
            const sg_object_view* object) {
    const sg_plugin& d = plugin_.descriptor();
    const void* instance = plugin_.instance();
    const sg_host& host = state_.host();
    r_.current.relation = static_cast<std::int32_t>(rel);
    r_.current.mode = mode;
    r_.current.has_object = object != nullptr ? 1 : 0;
    copy_view(subject, r_.current.subject);
    if (object != nullptr) copy_view(*object, r_.current.object);
    if (how == Pass::kWarmUp) {
      (void)d.evaluate(instance, rel, mode, &subject, object, &host);
      if (d.explain != nullptr) (void)d.explain(instance, rel, mode, &subject, object, &host, &explained_[0]);
      return;
    }
    const std::uint64_t before = sg::probe::allocations();
    sg::probe::arm();
    const std::uint64_t t0 = now_ns();
    const std::int32_t v1 = d.evaluate(instance, rel, mode, &subject, object, &host);
    const std::uint64_t t1 = now_ns();
    const std::int32_t v2 = d.evaluate(instance, rel, mode, &subject, object, &host);
    sg::probe::disarm();
    const std::uint64_t allocs = sg::probe::allocations() - before;
    if (how == Pass::kReplay) {
      compare_with_first(v1);
      return;
    }
    if (how == Pass::kRecordFirst && first_answers_.size() < first_answers_.capacity()) first_answers_.push_back(v1);
    ++r_.calls;
    if (times_us_.size() < times_us_.capacity()) times_us_.push_back(static_cast<double>(t1 - t0) / 1e3);
    record(v1, v2, allocs);
    if (object != nullptr && v1 == SG_HOLDS) check_reach(rel, subject, *object);
    if (d.explain != nullptr) call_explain(rel, mode, subject, object, v1);
  }

  // explain on the same input, twice, under the probe, into buffers full of
  // a pattern (so that text the plugin did not terminate shows): against
  // evaluate's answer `evaluated`, against itself, against its rules.
  void call_explain(sg_relation_index rel, sg_mode mode, const sg_object_view& subject, const sg_object_view* object,
                    std::int32_t evaluated) {
    const sg_plugin& d = plugin_.descriptor();
    for (sg_explanation& e : explained_) e = kUnwritten;
    const std::uint64_t before = sg::probe::allocations();
    sg::probe::arm();
    const std::int32_t e1 = d.explain(plugin_.instance(), rel, mode, &subject, object, &state_.host(), &explained_[0]);
    const std::int32_t e2 = d.explain(plugin_.instance(), rel, mode, &subject, object, &state_.host(), &explained_[1]);
    sg::probe::disarm();
    const std::uint64_t allocs = sg::probe::allocations() - before;
    ++r_.explain_calls;
    if (allocs > 0) {
      if (r_.explain_allocating++ == 0) r_.first_explain_alloc = r_.current;
      r_.explain_max_allocations = std::max(r_.explain_max_allocations, (allocs + 1) / 2);
    }
    if (e1 != evaluated && r_.explain_mismatches++ == 0) {
      r_.first_explain_mismatch = r_.current;
      r_.explain_mismatch_evaluate = evaluated;
      r_.explain_mismatch_explain = e1;
    }
    if (e1 < 0) return;  // an error status: *out means nothing (errors are evaluate's check)
    const bool formed = well_formed(explained_[0], e1) && well_formed(explained_[1], e2);
    if (!formed) return;
    if ((e1 != e2 || !same(explained_[0], explained_[1])) && r_.explain_nondeterministic++ == 0) {
      r_.first_explain_nondet = r_.current;
    }
  }

  // The reach contract (sg/plugin.h, reach): a predicate holds only for
  // pairs whose surfaces are at most its declared reach apart, or the
  // engine's broadphase, which pairs only objects within the largest reach,
  // never asks it. Measured by the host's own surface distance, with a
  // tolerance for its numerics (1 um, or 1e-6 of the distance).
  void check_reach(sg_relation_index rel, const sg_object_view& subject, const sg_object_view& object) {
    double distance = 0;
    const sg_host& host = state_.host();
    if (host.surface_distance(host.ctx, subject.index, object.index, &distance) != SG_OK) return;
    ++r_.reach_holding_pairs;
    r_.reach_max_distance = std::max(r_.reach_max_distance, distance);
    const double declared = rel < reach_.size() ? reach_[rel] : 0.0;
    if (distance <= declared + std::max(1e-6, 1e-6 * distance)) return;
    if (r_.reach_violations++ == 0) {
      r_.first_reach_violation = r_.current;
      r_.reach_first_distance = distance;
      r_.reach_first_declared = declared;
    }
  }

  // The rules of sg_explanation (sg/plugin.h); the first break is described.
  bool well_formed(const sg_explanation& e, std::int32_t answer) {
    const char* problem = nullptr;
    std::uint32_t at = 0;
    bool unmet = false;
    if (e.measure_count > SG_EXPLAIN_MAX_MEASURES) {
      problem = "measure_count";
    } else if (std::memchr(e.text, '\0', sizeof e.text) == nullptr) {
      problem = "text";
    } else {
      for (; at < e.measure_count && problem == nullptr; ++at) {
        const sg_measure& m = e.measures[at];
        if (m.name == nullptr) problem = "name";
        else if (m.unit > SG_UNIT_COUNT) problem = "unit";
        else if (m.kind != SG_PARAM_UPPER && m.kind != SG_PARAM_LOWER && m.kind != SG_PARAM_NUMBER) problem = "kind";
        else if (m.met != 0 && m.met != 1) problem = "met";
        unmet = unmet || m.met == 0;
      }
      if (problem != nullptr) --at;
    }
    if (problem == nullptr && answer == SG_HOLDS && unmet) problem = "holds_unmet";
    if (problem == nullptr && answer == SG_DOES_NOT_HOLD && !unmet && e.text[0] == '\0') problem = "no_reason";
    if (problem == nullptr) return true;
    if (r_.explain_malformed++ == 0) {
      r_.first_explain_malformed = r_.current;
      describe_problem(problem, e, at);
    }
    return false;
  }

  void describe_problem(const std::string_view problem, const sg_explanation& e, std::uint32_t at) {
    char* out = r_.explain_problem;
    const std::size_t n = sizeof r_.explain_problem;
    const unsigned i = at;
    int written = 0;
    if (problem == "measure_count") {
      written = std::snprintf(out, n, "measure_count %u is more than SG_EXPLAIN_MAX_MEASURES (%u)",
                              static_cast<unsigned>(e.measure_count), static_cast<unsigned>(SG_EXPLAIN_MAX_MEASURES));
    } else if (problem == "text") {
      written = std::snprintf(out, n, "the text has no NUL in its %u bytes", static_cast<unsigned>(SG_EXPLAIN_TEXT_SIZE));
    } else if (problem == "name") {
      written = std::snprintf(out, n, "measure %u has no name (NULL)", i);
    } else if (problem == "unit") {
      written = std::snprintf(out, n, "measure %u has an unknown unit %u", i, static_cast<unsigned>(e.measures[at].unit));
    } else if (problem == "kind") {
      written = std::snprintf(out, n, "measure %u has an unknown kind %u", i, static_cast<unsigned>(e.measures[at].kind));
    } else if (problem == "met") {
      written = std::snprintf(out, n, "measure %u has met = %d, neither 0 nor 1", i, static_cast<int>(e.measures[at].met));
    } else if (problem == "holds_unmet") {
      written = std::snprintf(out, n, "it answered SG_HOLDS with an unmet measure");
    } else {
      written = std::snprintf(out, n, "it answered SG_DOES_NOT_HOLD with no reason (no unmet measure, no text)");
    }
    if (written < 0) out[0] = '\0';
  }

  // Two explanations alike, field by field (numbers bit for bit).
  static bool same(const sg_explanation& a, const sg_explanation& b) noexcept {
    if (a.measure_count != b.measure_count || std::strcmp(a.text, b.text) != 0) return false;
    for (std::uint32_t i = 0; i < a.measure_count; ++i) {
      const sg_measure& x = a.measures[i];
      const sg_measure& y = b.measures[i];
      if (x.name != y.name || x.unit != y.unit || x.kind != y.kind || x.met != y.met ||
          std::bit_cast<std::uint64_t>(x.value) != std::bit_cast<std::uint64_t>(y.value) ||
          std::bit_cast<std::uint64_t>(x.threshold) != std::bit_cast<std::uint64_t>(y.threshold)) {
        return false;
      }
    }
    return true;
  }

  void compare_with_first(std::int32_t v) {
    ++r_.replayed;
    if (replay_at_ < first_answers_.size() && first_answers_[replay_at_] != v) {
      if (r_.replay_mismatches++ == 0) r_.first_replay_mismatch = r_.current;
    }
    ++replay_at_;
  }

  // What one measured call showed: allocations, a second answer that
  // differs, an error status, an answer that is no answer.
  void record(std::int32_t v1, std::int32_t v2, std::uint64_t allocs) {
    if (allocs > 0) {
      r_.allocations += allocs;
      if (r_.calls_allocating++ == 0) r_.first_alloc = r_.current;
      r_.max_allocations_per_call = std::max(r_.max_allocations_per_call, (allocs + 1) / 2);
    }
    if (v1 != v2 && r_.nondeterministic++ == 0) {
      r_.first_nondet = r_.current;
      r_.nondet_a = v1;
      r_.nondet_b = v2;
    }
    if (v1 < 0) {
      if (r_.errors++ == 0) {
        r_.first_error = r_.current;
        r_.first_error_status = v1;
      }
    } else if (v1 != SG_HOLDS && v1 != SG_DOES_NOT_HOLD && r_.invalid++ == 0) {
      r_.first_invalid = r_.current;
      r_.first_invalid_value = v1;
    }
  }

  void percentiles() {
    if (times_us_.empty()) return;
    std::sort(times_us_.begin(), times_us_.end());
    r_.p50_us = times_us_[times_us_.size() / 2];
    r_.p99_us = times_us_[std::min(times_us_.size() - 1, times_us_.size() * 99 / 100)];
    r_.max_us = times_us_.back();
  }

  const Target& target_;
  sg::SceneState state_;
  const sg::LoadedPlugin& plugin_;
  const bool pairs_;
  const std::uint64_t calls_wanted_;
  Shared& r_;
  std::vector<sg::ObjectIndex> index_;
  std::vector<double> reach_;  // declared, by relation index
  std::vector<double> times_us_;
  std::vector<std::int32_t> first_answers_;
  sg_explanation explained_[2] = {};
  std::size_t replay_at_ = 0;
  std::int64_t t_ns_ = 0;
};

void drive(const sg::CellModel& model, const Target& target, const std::vector<GenObject>& objects,
           std::uint64_t calls_wanted, std::uint64_t seed, Shared& r) {
  Driver(model, target, calls_wanted, r).run(objects, seed);
}

// ---------------------------------------------------------------- report

const char* kind_name(sg_plugin_kind k) {
  switch (k) {
    case SG_KIND_ATTRIBUTE: return "attribute";
    case SG_KIND_PREDICATE: return "predicate";
    case SG_KIND_DERIVED: return "derived";
    default: return "unknown";
  }
}
const char* param_kind_name(sg_param_kind k) {
  switch (k) {
    case SG_PARAM_UPPER: return "upper";
    case SG_PARAM_LOWER: return "lower";
    case SG_PARAM_NUMBER: return "number";
    case SG_PARAM_INTEGER: return "integer";
    case SG_PARAM_BOOLEAN: return "boolean";
    default: return "unknown";
  }
}

json view_json(const ViewCopy& v) {
  return json{{"id", v.id},
              {"type", v.type},
              {"position", {v.position[0], v.position[1], v.position[2]}},
              {"body_z_in_world", {v.rotation[2], v.rotation[5], v.rotation[8]}},
              {"closed", v.closed}};
}

json input_json(const CallInput& in, const sg_plugin& d) {
  json j{{"scene", in.scene}, {"scene_kind", in.scene_kind}};
  if (in.relation == -1) {
    j["where"] = "step()";
    return j;
  }
  if (in.relation >= 0 && static_cast<std::uint32_t>(in.relation) < d.relation_count) {
    j["relation"] = d.relations[in.relation].name;
  }
  j["mode"] = in.mode == SG_MODE_CREATE ? "create" : "destroy";
  j["subject"] = view_json(in.subject);
  if (in.has_object) j["object"] = view_json(in.object);
  return j;
}

std::string view_text(const ViewCopy& v) {
  std::ostringstream o;
  o << v.id << " [" << v.type << "] at (" << v.position[0] << ", " << v.position[1] << ", " << v.position[2]
    << "), body z (" << v.rotation[2] << ", " << v.rotation[5] << ", " << v.rotation[8] << ")";
  return o.str();
}

std::string input_text(const CallInput& in, const sg_plugin& d) {
  std::string s = "scene " + std::to_string(in.scene) + " (" + in.scene_kind + ")";
  if (in.relation == -1) return s + ", in the engine's step()";
  if (in.relation >= 0 && static_cast<std::uint32_t>(in.relation) < d.relation_count) {
    s += std::string(", ") + d.relations[in.relation].name;
  }
  s += std::string(" ") + (in.mode == SG_MODE_CREATE ? "create" : "destroy") + ", subject " + view_text(in.subject);
  if (in.has_object) s += ", object " + view_text(in.object);
  return s;
}

struct Check {
  std::string name;
  bool pass;
  std::string detail;
  json extra = json::object();
};

// The checks made so far and the report's other fields; finish() prints it.
class Report {
 public:
  explicit Report(const Options& o) : o_(o), out_{{"plugin", o.plugin.string()}} {}

  void add(Check c) { checks_.push_back(std::move(c)); }
  json& out() noexcept { return out_; }

  // Prints the report; 0 if every check passed, else 1.
  int finish() const {
    bool all = true;
    for (const Check& c : checks_) all = all && c.pass;
    const int exit_code = all ? sg::cli::kExitOk : sg::cli::kExitFailure;
    if (o_.json) {
      json out = out_;
      json cs = json::array();
      for (const Check& c : checks_) {
        json j{{"name", c.name}, {"pass", c.pass}, {"detail", c.detail}};
        j.update(c.extra);
        cs.push_back(j);
      }
      out["checks"] = cs;
      out["pass"] = all;
      std::cout << out.dump(2) << "\n";
    } else {
      for (const Check& c : checks_) std::cout << "  " << (c.pass ? "PASS " : "FAIL ") << c.name << ": " << c.detail << "\n";
      std::cout << (all ? "PASS" : "FAIL") << " " << o_.plugin.string() << "\n";
    }
    return exit_code;
  }

 private:
  const Options& o_;
  json out_;
  std::vector<Check> checks_;
};

// The cell plugin-check builds when no --config is given: one type of every
// shape and the plugin under test, with no tables, so that step() only keeps
// poses and geometry and every evaluate call is the check's own.
std::string generated_cell(const fs::path& dir, const std::string& name, const std::string& library,
                           const std::string& params_inner) {
  std::ostringstream s;
  s << "plugin = [{ name = \"" << name << "\"" << (library == name ? "" : ", library = \"" + library + "\"")
    << (params_inner.empty() ? "" : ", ") << params_inner << " }]\n\n"
    << "[cell]\nname = \"plugin_check\"\n\n[capacity]\nobjects = 64\ntriplets = 4096\n\n"
    << "[types.box]\nshape = \"box\"\nsize_m = [0.08, 0.05, 0.03]\n\n"
    << "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n\n"
    << "[types.cylinder]\nshape = \"cylinder\"\nradius_m = 0.02\nheight_m = 0.1\n\n"
    << "[types.cone]\nshape = \"cone\"\nradius_m = 0.025\nheight_m = 0.05\n\n"
    << "[types.sphere]\nshape = \"sphere\"\nradius_m = 0.03\n\n"
    << "[types.gripper]\nshape = \"gripper\"\n\n"
    << "[plugins]\nsearch_path = [" << json(dir.string()).dump() << "]\n";
  return s.str();
}

// ---------------------------------------------------------------- command line

// The keys of a TOML inline table "{ ... }", without the braces ("" for
// "{ }"); nullopt when the text is no inline table.
std::optional<std::string> inline_table_keys(const std::string& p) {
  const auto first = p.find_first_not_of(" \t\n");
  const auto last = p.find_last_not_of(" \t\n");
  if (first == std::string::npos || p[first] != '{' || p[last] != '}' || first == last) return std::nullopt;
  std::string inner = p.substr(first + 1, last - first - 1);
  if (inner.find_first_not_of(" \t\n") == std::string::npos) inner.clear();
  return inner;
}

// --calls: a whole number of calls, at least one.
const CLI::Validator kCount(
    [](const std::string& text) {
      const bool digits = !text.empty() && text.size() <= 18 && text.find_first_not_of("0123456789") == std::string::npos;
      return digits && text.find_first_not_of('0') != std::string::npos ? std::string()
                                                                        : "must be a count >= 1, not '" + text + "'";
    },
    "N>=1");

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  sg::cli::CommandLine line("sg plugin-check", kDescription);
  CLI::App& app = line.app();
  app.footer(kExitStatus);
  app.add_option("plugin", o.plugin, "the plugin file to check")->required()->option_text("PATH.so");
  CLI::Option* params = app.add_option("--params", o.params,
                                       "the plugin's parameters as a TOML inline table, e.g. "
                                       "'{ distance_m = { create = 0.01, destroy = 0.02 } }'")
                            ->option_text("TABLE");
  app.add_option("--config", o.config,
                 "check the plugin inside this cell (its types, its other plugins, "
                 "its tables); excludes --params (a cell has its parameters)")
      ->option_text("CELL.toml")
      ->excludes(params);
  app.add_option("--plugin", o.plugin_name,
                 "which plugin of a file that holds several (sg_plugin_entries), and with --config the cell's "
                 "[[plugin]] NAME (default: the file's stem)")
      ->option_text("NAME");
  app.add_option("--calls", o.calls,
                 "evaluate calls to measure (default 20000; every kind of scene is visited at least once "
                 "whatever N)")
      ->option_text("N")
      ->check(kCount);
  app.add_option("--seed", o.seed, "seed of the generated poses (default 1)")->option_text("S");
  sg::io::Format format = sg::io::Format::kText;
  sg::cli::add_format_option(app, format);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  o.json = format == sg::io::Format::kJson;
  if (o.params) {
    const std::optional<std::string> keys = inline_table_keys(*o.params);
    if (!keys) return line.usage_error("--params: a TOML inline table is expected, e.g. '{ distance_m = 0.02 }'");
    o.params_inner = *keys;
  }
  return o;
}

// ---------------------------------------------------------------- 1. load

json params_json(const sg_plugin& d) {
  json params = json::array();
  for (std::uint32_t i = 0; i < d.param_count; ++i) {
    const sg_param_spec& p = d.params[i];
    params.push_back({{"name", p.name}, {"kind", param_kind_name(p.kind)}, {"default_create", p.default_create},
                      {"default_destroy", p.default_destroy}, {"min", p.min}, {"max", p.max},
                      {"help", p.help != nullptr ? p.help : ""}});
  }
  return params;
}

void describe_json(const sg_plugin& d, json& out) {
  json rels = json::array();
  for (std::uint32_t i = 0; i < d.relation_count; ++i) rels.push_back(d.relations[i].name);
  out["abi_version"] = d.abi_version;
  out["host_abi_version"] = SG_PLUGIN_ABI_VERSION;
  out["struct_size"] = d.struct_size;
  out["host_struct_size"] = sizeof(sg_plugin);
  out["name"] = d.name;
  out["version"] = d.version != nullptr ? d.version : "";
  out["kind"] = kind_name(d.kind);
  out["relations"] = rels;
  out["parameters"] = params_json(d);
  out["explain"] = d.explain != nullptr;
}

void describe_text(const sg::LoadedPlugin& lib) {
  using sg::number_text;
  const sg_plugin& d = lib.descriptor();
  std::cout << "plugin     " << lib.file().string() << "\n"
            << "abi        version " << d.abi_version << " (host " << SG_PLUGIN_ABI_VERSION << "), struct "
            << d.struct_size << " bytes (host " << sizeof(sg_plugin) << ")\n"
            << "name       " << d.name << " " << (d.version != nullptr ? d.version : "") << ", " << kind_name(d.kind)
            << "\n"
            << "relations ";
  for (std::uint32_t i = 0; i < d.relation_count; ++i) std::cout << " " << d.relations[i].name;
  std::cout << "\nexplain    " << (d.explain != nullptr ? "provided" : "not provided") << "\n";
  std::cout << "parameters" << (d.param_count == 0 ? " none" : "") << "\n";
  for (std::uint32_t i = 0; i < d.param_count; ++i) {
    const sg_param_spec& p = d.params[i];
    std::cout << "  " << p.name << " (" << param_kind_name(p.kind) << ") create " << number_text(p.default_create)
              << " destroy " << number_text(p.default_destroy) << " in [" << number_text(p.min) << ", "
              << number_text(p.max) << "]: " << (p.help != nullptr ? p.help : "") << "\n";
  }
}

// Through the real loader; a cell loads the plugin by its file name.
std::variant<sg::LoadedPlugin, sg::PluginFailure> load(const Options& o, Report& report) {
  std::error_code ec;
  const fs::path file = fs::absolute(o.plugin, ec);
  auto loaded = sg::load_plugin_library(file, o.plugin_name.empty() ? file.stem().string() : o.plugin_name);
  if (const auto* f = std::get_if<sg::PluginFailure>(&loaded)) {
    report.add({"load", false, std::string(sg::to_string(f->reason)) + ": " + f->message,
                {{"reason", sg::to_string(f->reason)}}});
    return loaded;
  }
  const sg::LoadedPlugin& lib = std::get<sg::LoadedPlugin>(loaded);
  describe_json(lib.descriptor(), report.out());
  if (!o.json) describe_text(lib);
  report.add({"load", true, "ABI " + std::to_string(lib.descriptor().abi_version) + ", descriptor valid"});
  return loaded;
}

// ---------------------------------------------------------------- 2. create

// The cell: --config's, or the generated one with --params. An exit code
// instead when the run ends here (--config unreadable: 2; --params refused:
// the report, 1).
std::variant<sg::CellConfig, int> cell_config(const Options& o, const sg::LoadedPlugin& lib, Report& report) {
  if (o.config) {
    sg::Expected<sg::CellConfig> config = sg::load_cell_config(*o.config);
    if (!config) {
      std::cerr << "sg plugin-check: " << config.error().message << "\n";
      return sg::cli::kExitBadInput;
    }
    return std::move(*config);
  }
  sg::Expected<sg::CellConfig> config = sg::parse_cell_config(
      generated_cell(lib.file().parent_path(), lib.descriptor().name, lib.file().stem().string(), o.params_inner),
      "plugin-check cell (--params)");
  if (!config) {
    report.add({"create", false,
                std::string(sg::to_string(sg::PluginLoadError::kBadParameters)) + ": " + config.error().message});
    return report.finish();
  }
  return std::move(*config);
}

// The model's plugin that is the file under test, or a failed "create" check.
std::optional<Target> find_target(const Options& o, const sg::LoadedPlugin& lib, const sg::CellModel& model,
                                  Report& report) {
  const sg_plugin& d = lib.descriptor();
  const std::string name = o.config && !o.plugin_name.empty() ? o.plugin_name : std::string(d.name);
  for (std::uint32_t i = 0; i < model.plugins().size(); ++i) {
    const sg::LoadedPlugin& p = model.plugins()[i];
    if (p.descriptor().name != name) continue;
    std::error_code ec;
    if (fs::canonical(p.file(), ec) != lib.file()) {
      report.add({"create", false,
                  "the cell loads '" + name + "' from " + p.file().string() + ", not from " + lib.file().string()});
      return std::nullopt;
    }
    Target target{i, {}, d.kind};
    for (std::uint32_t r = 0; r < d.relation_count; ++r) target.relations.push_back(r);
    return target;
  }
  report.add({"create", false, "the cell has no [[plugin]] '" + name + "'"});
  return std::nullopt;
}

// An instance through a real CellModel (the config loader's parameter
// checks, create()); a failed "create" check if there is none.
std::optional<Target> create(const Options& o, const sg::LoadedPlugin& lib, const sg::Expected<sg::CellModel>& model,
                             Report& report) {
  if (!model) {
    report.add({"create", false, model.error().message});
    return std::nullopt;
  }
  std::optional<Target> target = find_target(o, lib, *model, report);
  if (target) {
    report.add({"create", true,
                o.params ? "with " + *o.params : (o.config ? "with the cell's parameters" : "with the defaults")});
  }
  return target;
}

sg::Expected<sg::CellModel> build_model(const Options& o, const sg::CellConfig& config) {
  std::vector<fs::path> default_dirs;
  std::error_code ec;
  if (const fs::path exe = fs::read_symlink("/proc/self/exe", ec); !ec && o.config) {
    default_dirs.push_back(sg::default_plugin_dir_for(exe));
  }
  return sg::CellModel::build(config, default_dirs);
}

// Two objects of every type of the cell.
std::vector<GenObject> objects_of(const sg::CellModel& model) {
  std::vector<GenObject> objects;
  for (const sg::ObjectType& t : model.types()) {
    for (int k = 1; k <= 2 && objects.size() + 1 < model.config().max_objects; ++k) {
      objects.push_back({t.name + "_" + std::to_string(k), t.name, height_of(t), half_width_of(t)});
    }
  }
  return objects;
}

// ---------------------------------------------------------------- 3. the child

struct ChildEnd {
  int status = 0;
  bool hung = false;
};

// Waits for the child, killing it after 300 s.
ChildEnd wait_for(pid_t child) {
  ChildEnd end;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (waitpid(child, &end.status, WNOHANG) != child) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(child, SIGKILL);
      waitpid(child, &end.status, 0);
      end.hung = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return end;
}

// evaluate, in a child: the parent survives whatever the plugin does. The
// child's results in `shared` (MAP_SHARED); nullopt (reported) if the child
// could not be started.
std::optional<ChildEnd> run_child(const sg::CellModel& model, const Target& target,
                                  const std::vector<GenObject>& objects, const Options& o, Shared*& shared) {
  void* mem = mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) {
    std::cerr << "sg plugin-check: mmap: " << std::generic_category().message(errno) << "\n";
    return std::nullopt;
  }
  shared = new (mem) Shared{};
  std::cout.flush();
  const pid_t child = fork();
  if (child < 0) {
    std::cerr << "sg plugin-check: fork: " << std::generic_category().message(errno) << "\n";
    return std::nullopt;
  }
  if (child == 0) {
    drive(model, target, objects, o.calls, o.seed, *shared);
    _exit(0);
  }
  return wait_for(child);
}

// ---------------------------------------------------------------- 3. the verdicts

void check_crash(const ChildEnd& end, const Shared& r, const sg_plugin& d, const std::string& scenes, Report& report) {
  if (end.hung) {
    report.add({"crash", false, "evaluate did not finish in 300 s; last input: " + input_text(r.current, d),
                {{"input", input_json(r.current, d)}}});
  } else if (WIFSIGNALED(end.status)) {
    const int sig = WTERMSIG(end.status);
    report.add({"crash", false,
                "the child died of signal " + std::to_string(sig) + " (" + signal_text(sig) + ") on " +
                    input_text(r.current, d),
                {{"signal", sig}, {"signal_name", signal_text(sig)}, {"input", input_json(r.current, d)}}});
  } else if (!WIFEXITED(end.status) || WEXITSTATUS(end.status) != 0 || r.finished == 0) {
    report.add({"crash", false,
                "the child ended with status " + std::to_string(WEXITSTATUS(end.status)) + " on " +
                    input_text(r.current, d)});
  } else {
    report.add({"crash", true, "none in " + std::to_string(r.calls) + " calls over " + scenes});
  }
}

void check_allocations(const Shared& r, const sg_plugin& d, Report& report) {
  if (r.canary_ok == 0) {
    report.add({"allocations", false, "the allocation probe's canary failed: its zeros would mean nothing"});
    return;
  }
  Check c{"allocations", r.calls_allocating == 0, "0 per call",
          {{"allocating_calls", r.calls_allocating}, {"max_per_call", r.max_allocations_per_call}}};
  if (r.calls_allocating > 0) {
    c.detail = std::to_string(r.calls_allocating) + " of " + std::to_string(r.calls) + " calls allocated (up to " +
               std::to_string(r.max_allocations_per_call) + " per call), first on " + input_text(r.first_alloc, d);
    c.extra["input"] = input_json(r.first_alloc, d);
  }
  report.add(c);
}

void check_determinism(const Shared& r, const sg_plugin& d, Report& report) {
  Check c{"determinism", r.nondeterministic == 0 && r.replay_mismatches == 0,
          "each call twice and scene 0 replayed (" + std::to_string(r.replayed) + " calls): same answers",
          {{"differing_calls", r.nondeterministic}, {"replay_mismatches", r.replay_mismatches}}};
  if (r.nondeterministic > 0) {
    c.detail = std::to_string(r.nondeterministic) + " of " + std::to_string(r.calls) +
               " calls answered differently the second time (" + std::to_string(r.nondet_a) + " then " +
               std::to_string(r.nondet_b) + "), first on " + input_text(r.first_nondet, d);
    c.extra["input"] = input_json(r.first_nondet, d);
  } else if (r.replay_mismatches > 0) {
    c.detail = std::to_string(r.replay_mismatches) + " of " + std::to_string(r.replayed) +
               " answers changed when scene 0 was replayed, first on " + input_text(r.first_replay_mismatch, d);
    c.extra["input"] = input_json(r.first_replay_mismatch, d);
  }
  report.add(c);
}

void check_errors(const Shared& r, const sg_plugin& d, Report& report) {
  Check c{"errors", r.errors == 0 && r.invalid == 0 && r.engine_plugin_errors == 0, "none",
          {{"errors", r.errors}, {"invalid", r.invalid}}};
  if (r.errors > 0) {
    c.detail = std::to_string(r.errors) + " of " + std::to_string(r.calls) + " calls returned a negative status (" +
               std::to_string(r.first_error_status) + " first), first on " + input_text(r.first_error, d);
    c.extra["input"] = input_json(r.first_error, d);
  } else if (r.invalid > 0) {
    c.detail = std::to_string(r.invalid) + " calls answered " + std::to_string(r.first_invalid_value) +
               ", neither SG_HOLDS nor SG_DOES_NOT_HOLD, first on " + input_text(r.first_invalid, d);
    c.extra["input"] = input_json(r.first_invalid, d);
  } else if (r.engine_plugin_errors > 0) {
    c.detail = std::to_string(r.engine_plugin_errors) + " plugin errors counted by the engine's step() in the cell";
  }
  report.add(c);
}

const char* answer_name(std::int32_t v) {
  switch (v) {
    case SG_HOLDS: return "holds";
    case SG_DOES_NOT_HOLD: return "does not hold";
    default: return v < 0 ? "an error status" : "no answer";
  }
}

// explain, if the plugin has one: the same answers as evaluate, its rules,
// no allocation, determinism; the first break reported with its input.
void check_explain(const Shared& r, const sg_plugin& d, Report& report) {
  if (d.explain == nullptr) {
    report.add({"explain", true, "not provided", {{"provided", false}}});
    return;
  }
  Check c{"explain", true,
          std::to_string(r.explain_calls) + " calls: the answers of evaluate, 0 allocations, well-formed, the same "
                                            "explanation twice",
          {{"provided", true},
           {"calls", r.explain_calls},
           {"mismatches", r.explain_mismatches},
           {"malformed", r.explain_malformed},
           {"allocating_calls", r.explain_allocating},
           {"differing_calls", r.explain_nondeterministic}}};
  if (r.explain_mismatches > 0) {
    c.detail = std::to_string(r.explain_mismatches) + " of " + std::to_string(r.explain_calls) + " calls answered " +
               std::to_string(r.explain_mismatch_explain) + " (" + answer_name(r.explain_mismatch_explain) +
               ") where evaluate answered " + std::to_string(r.explain_mismatch_evaluate) + " (" +
               answer_name(r.explain_mismatch_evaluate) + "), first on " + input_text(r.first_explain_mismatch, d);
    c.extra["input"] = input_json(r.first_explain_mismatch, d);
  } else if (r.explain_malformed > 0) {
    c.detail = std::to_string(r.explain_malformed) + " of " + std::to_string(r.explain_calls) +
               " explanations break the rules of sg_explanation, first: " + r.explain_problem + ", on " +
               input_text(r.first_explain_malformed, d);
    c.extra["input"] = input_json(r.first_explain_malformed, d);
  } else if (r.explain_allocating > 0) {
    c.detail = std::to_string(r.explain_allocating) + " of " + std::to_string(r.explain_calls) +
               " explain calls allocated (up to " + std::to_string(r.explain_max_allocations) + " per call), first on " +
               input_text(r.first_explain_alloc, d);
    c.extra["input"] = input_json(r.first_explain_alloc, d);
  } else if (r.explain_nondeterministic > 0) {
    c.detail = std::to_string(r.explain_nondeterministic) + " of " + std::to_string(r.explain_calls) +
               " explain calls explained differently the second time, first on " +
               input_text(r.first_explain_nondet, d);
    c.extra["input"] = input_json(r.first_explain_nondet, d);
  }
  c.pass = r.explain_mismatches == 0 && r.explain_malformed == 0 && r.explain_allocating == 0 &&
           r.explain_nondeterministic == 0;
  report.add(c);
}

// Predicates: every pair that held lay within the declared reach.
void check_reach(const Shared& r, const sg_plugin& d, Report& report) {
  using sg::number_text;
  if (d.kind != SG_KIND_PREDICATE) return;  // attributes and derived attributes have no pairs
  Check c{"reach", r.reach_violations == 0,
          std::to_string(r.reach_holding_pairs) + " pairs held, the farthest at a surface distance of " +
              number_text(r.reach_max_distance) + " m: all within the declared reach",
          {{"holding_pairs", r.reach_holding_pairs},
           {"violations", r.reach_violations},
           {"max_holding_distance_m", r.reach_max_distance}}};
  if (r.reach_holding_pairs == 0) c.detail = "no pair held in the generated scenes: nothing to compare the reach with";
  if (r.reach_violations > 0) {
    const CallInput& in = r.first_reach_violation;
    c.detail = std::to_string(r.reach_violations) + " of " + std::to_string(r.reach_holding_pairs) +
               " holding pairs lie beyond the reach; first: it holds at a surface distance of " +
               number_text(r.reach_first_distance) + " m, but reach() declared " +
               number_text(r.reach_first_declared) + " m, on " + input_text(in, d) +
               ". The engine pairs only objects within the reach: this triplet would appear late and vanish "
               "early. reach() must return at least the largest distance at which the relation holds under "
               "its destroy threshold";
    c.extra["input"] = input_json(in, d);
    c.extra["distance_m"] = r.reach_first_distance;
    c.extra["declared_reach_m"] = r.reach_first_declared;
  }
  report.add(c);
}

void report_time(const Shared& r, Report& report) {
  using sg::number_text;
  report.add({"time", true,
              "p50 " + number_text(r.p50_us) + " us, p99 " + number_text(r.p99_us) + " us, max " +
                  number_text(r.max_us) + " us per call (reported, not judged)",
              {{"p50_us", r.p50_us}, {"p99_us", r.p99_us}, {"max_us", r.max_us}}});
}

// 3. evaluate in the child, and its verdicts.
int evaluate_checks(const Options& o, const sg::CellModel& model, const Target& target, const sg_plugin& d,
                    Report& report) {
  const std::vector<GenObject> objects = objects_of(model);
  Shared* shared = nullptr;
  const std::optional<ChildEnd> end = run_child(model, target, objects, o, shared);
  if (!end) return sg::cli::kExitFailure;
  const Shared& r = *shared;
  const std::string scenes = std::to_string(r.scenes) + " scenes of " + std::to_string(objects.size()) +
                             " objects (" + std::to_string(model.types().size()) + " types)";
  report.out()["calls"] = r.calls;
  report.out()["scenes"] = r.scenes;
  check_crash(*end, r, d, scenes, report);
  if (r.finished == 0) return report.finish();
  check_allocations(r, d, report);
  check_determinism(r, d, report);
  check_errors(r, d, report);
  check_explain(r, d, report);
  check_reach(r, d, report);
  report_time(r, report);
  return report.finish();
}

// The three steps, each ending the run when it fails.
int run(const Options& o) {
  Report report(o);
  const auto loaded = load(o, report);
  if (!std::holds_alternative<sg::LoadedPlugin>(loaded)) return report.finish();
  const sg::LoadedPlugin& lib = std::get<sg::LoadedPlugin>(loaded);
  const auto config = cell_config(o, lib, report);
  if (const int* exit = std::get_if<int>(&config)) return *exit;
  const sg::Expected<sg::CellModel> model = build_model(o, std::get<sg::CellConfig>(config));
  if (model && o.config) {  // the generated cell has no tables on purpose: its warnings would be noise
    json warnings = json::array();
    for (const std::string& w : model->warnings()) {
      std::cerr << "sg plugin-check: warning: " << w << "\n";
      warnings.push_back(w);
    }
    report.out()["warnings"] = std::move(warnings);
  }
  const std::optional<Target> target = create(o, lib, model, report);
  if (!target) return report.finish();
  return evaluate_checks(o, *model, *target, lib.descriptor(), report);
}

int plugin_check(int argc, char** argv) {
  const std::variant<Options, int> parsed = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&parsed)) return *exit;
  return run(std::get<Options>(parsed));
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sg plugin-check", plugin_check, argc, argv); }
