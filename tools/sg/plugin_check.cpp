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
#include <vector>

#include "alloc_probe.hpp"
#include "sg/io/cli.hpp"
#include "sg/cell_model.hpp"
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

constexpr const char* kUsage = R"(usage: sg plugin-check PATH.so [options]

Loads a plugin through sg's loader and checks it against the plugin contract
(docs/PLUGINS.md "Checking a plugin"): ABI, descriptor, parameters, then, in a
child process, evaluate over generated objects of every shape and poses
(scattered, stacked and touching, tilted, on a side, upside down, coincident,
grazing, far apart, extreme): zero allocations per call, the same answer for
the same input, no error status, no crash; time per call is reported.

Options:
  --params TABLE        the plugin's parameters as a TOML inline table,
                        e.g. '{ distance_m = { create = 0.01, destroy = 0.02 } }'
  --config CELL.toml    check the plugin inside this cell (its types, its other
                        plugins, its tables) ...
  --plugin NAME         ... as the cell's [[plugin]] NAME (default: the plugin's name)
  --calls N             evaluate calls to measure (default 20000; every kind of
                        scene is visited at least once whatever N)
  --seed S              seed of the generated poses (default 1)
  --format text|json    output (default text)
  -h, --help            this text

Exit status: 0 every check passed, 1 a check failed, 2 bad command line.
)";

struct Options {
  fs::path plugin;
  std::optional<std::string> params;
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
  std::uint32_t mode;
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

struct GenObject {
  std::string id;
  std::string type;
  double height;
};

const char* const kSceneKinds[] = {"scattered", "stacked", "tilted", "on_a_side", "upside_down",
                                   "coincident", "grazing", "far_apart", "extreme"};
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
      default:  // extreme: far from the origin, below the table, tiny offsets
        s.position = {1e5 + 1e-12 * static_cast<double>(i), -1e5, i % 2 ? -1e3 : 1e-12};
        s.orientation = random_rotation();
        break;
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

void drive(const sg::CellModel& model, const Target& target, const std::vector<GenObject>& objects,
           std::uint64_t calls_wanted, std::uint64_t seed, Shared& r) {
  sg::SceneState state(model);
  const sg_host& host = state.host();
  const sg::LoadedPlugin& plugin = model.plugins()[target.plugin];
  const sg_plugin& d = plugin.descriptor();
  void* const instance = plugin.instance();
  const bool pairs = target.kind == SG_KIND_PREDICATE;

  std::mt19937_64 rng(seed);
  std::vector<sg::PoseSample> samples, first_scene, away;
  samples.reserve(objects.size());
  std::vector<double> times_us;
  times_us.reserve(calls_wanted + 4096);
  std::vector<std::int32_t> first_answers;
  first_answers.reserve(std::size_t{4096} * 4);
  std::vector<sg::ObjectIndex> index;

  r.canary_ok = sg::probe::canary() ? 1 : 0;

  std::int64_t t_ns = 0;
  auto step_to = [&](const std::vector<sg::PoseSample>& s, std::uint32_t scene, const char* kind) {
    r.current.scene = scene;
    (void)std::snprintf(r.current.scene_kind, sizeof r.current.scene_kind, "%s", kind);
    r.current.relation = -1;  // a crash now is in the engine's own step()
    const sg::StepResult res = sg::step(state, sg::PoseFrame{t_ns += 10'000'000, std::span(s)});
    r.engine_plugin_errors += res.stats.plugin_errors;
  };
  // One pass over every (relation, mode, object or pair) of the current scene.
  // `record`: measure and check; `replay`: compare with first_answers.
  enum class Pass { kWarmUp, kMeasure, kRecordFirst, kReplay };
  std::size_t replay_at = 0;
  auto pass = [&](Pass how) {
    const auto n = static_cast<std::uint32_t>(index.size());
    for (const std::uint32_t rel : target.relations) {
      for (const std::uint32_t mode : {SG_MODE_CREATE, SG_MODE_DESTROY}) {
        for (std::uint32_t a = 0; a < n; ++a) {
          for (std::uint32_t b = 0; b < (pairs ? n : 1u); ++b) {
            if (pairs && a == b) continue;
            const sg_object_view& subject = state.object(index[a]).view;
            const sg_object_view* object = pairs ? &state.object(index[b]).view : nullptr;
            r.current.relation = static_cast<std::int32_t>(rel);
            r.current.mode = mode;
            r.current.has_object = pairs ? 1 : 0;
            copy_view(subject, r.current.subject);
            if (object != nullptr) copy_view(*object, r.current.object);
            if (how == Pass::kWarmUp) {
              (void)d.evaluate(instance, rel, mode, &subject, object, &host);
              continue;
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
              ++r.replayed;
              if (replay_at < first_answers.size() && first_answers[replay_at] != v1) {
                if (r.replay_mismatches++ == 0) r.first_replay_mismatch = r.current;
              }
              ++replay_at;
              continue;
            }
            if (how == Pass::kRecordFirst && first_answers.size() < first_answers.capacity()) {
              first_answers.push_back(v1);
            }
            ++r.calls;
            if (times_us.size() < times_us.capacity()) times_us.push_back(static_cast<double>(t1 - t0) / 1e3);
            if (allocs > 0) {
              r.allocations += allocs;
              if (r.calls_allocating++ == 0) r.first_alloc = r.current;
              r.max_allocations_per_call = std::max(r.max_allocations_per_call, (allocs + 1) / 2);
            }
            if (v1 != v2) {
              if (r.nondeterministic++ == 0) {
                r.first_nondet = r.current;
                r.nondet_a = v1;
                r.nondet_b = v2;
              }
            }
            if (v1 < 0) {
              if (r.errors++ == 0) {
                r.first_error = r.current;
                r.first_error_status = v1;
              }
            } else if (v1 != SG_HOLDS && v1 != SG_DOES_NOT_HOLD) {
              if (r.invalid++ == 0) {
                r.first_invalid = r.current;
                r.first_invalid_value = v1;
              }
            }
          }
        }
      }
    }
  };

  std::uint32_t scene = 0;
  // Every kind of scene at least once, then on until the calls wanted are made.
  for (; r.calls < calls_wanted || scene < kSceneKindCount; ++scene) {
    const std::size_t kind = scene % kSceneKindCount;
    generate_scene(kind, rng, objects, samples);
    step_to(samples, scene, kSceneKinds[kind]);
    if (index.empty()) {
      for (const GenObject& o : objects) {
        if (const auto i = state.find_object(o.id)) index.push_back(*i);
      }
      if (index.empty()) break;
      pass(Pass::kWarmUp);  // first calls may touch cold code and data, as sgd's warm-up does
      first_scene = samples;
      pass(Pass::kRecordFirst);
    } else {
      pass(Pass::kMeasure);
    }
    r.scenes = scene + 1;
  }
  // Replay scene 0 after moving everything away: the same poses must give
  // the same answers, whatever came between.
  if (!first_scene.empty()) {
    away = first_scene;
    for (sg::PoseSample& s : away) s.position[2] += 1000.0;
    step_to(away, scene, "moved_away");
    step_to(first_scene, 0, kSceneKinds[0]);
    pass(Pass::kReplay);
  }
  if (!times_us.empty()) {
    std::sort(times_us.begin(), times_us.end());
    r.p50_us = times_us[times_us.size() / 2];
    r.p99_us = times_us[std::min(times_us.size() - 1, times_us.size() * 99 / 100)];
    r.max_us = times_us.back();
  }
  r.current.relation = -2;
  r.finished = 1;
}

// ---------------------------------------------------------------- report

const char* kind_name(std::uint32_t k) {
  switch (k) {
    case SG_KIND_ATTRIBUTE: return "attribute";
    case SG_KIND_PREDICATE: return "predicate";
    case SG_KIND_DERIVED: return "derived";
    default: return "unknown";
  }
}
const char* param_kind_name(std::uint32_t k) {
  switch (k) {
    case SG_PARAM_UPPER: return "upper";
    case SG_PARAM_LOWER: return "lower";
    case SG_PARAM_NUMBER: return "number";
    default: return "unknown";
  }
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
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

std::string input_text(const CallInput& in, const sg_plugin& d) {
  std::ostringstream s;
  s << "scene " << in.scene << " (" << in.scene_kind << ")";
  if (in.relation == -1) {
    s << ", in the engine's step()";
    return s.str();
  }
  auto view = [](const ViewCopy& v) {
    std::ostringstream o;
    o << v.id << " [" << v.type << "] at (" << v.position[0] << ", " << v.position[1] << ", " << v.position[2]
      << "), body z (" << v.rotation[2] << ", " << v.rotation[5] << ", " << v.rotation[8] << ")";
    return o.str();
  };
  if (in.relation >= 0 && static_cast<std::uint32_t>(in.relation) < d.relation_count) {
    s << ", " << d.relations[in.relation].name;
  }
  s << " " << (in.mode == SG_MODE_CREATE ? "create" : "destroy") << ", subject " << view(in.subject);
  if (in.has_object) s << ", object " << view(in.object);
  return s.str();
}

struct Check {
  std::string name;
  bool pass;
  std::string detail;
  json extra = json::object();
};

std::optional<std::uint64_t> parse_count(std::string_view text) {
  if (text.empty() || text.size() > 18) return std::nullopt;
  std::uint64_t v = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return v;
}

int bad_usage(const std::string& why) {
  std::cerr << "sg plugin-check: " << why << "\n" << kUsage;
  return sg::cli::kExitBadInput;
}

// The cell plugin-check builds when no --config is given: one type of every
// shape and the plugin under test, with no tables, so that step() only keeps
// poses and geometry and every evaluate call is the check's own.
std::string generated_cell(const fs::path& dir, const std::string& name, const std::string& params_inner) {
  std::ostringstream s;
  s << "plugin = [{ name = \"" << name << "\"" << (params_inner.empty() ? "" : ", ") << params_inner << " }]\n\n"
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

}  // namespace

static int run_tool(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](const char* flag) -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      (void)flag;
      return std::string(argv[++i]);
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return sg::cli::kExitOk;
    } else if (a == "--params" || a == "--config" || a == "--plugin" || a == "--calls" || a == "--seed" ||
               a == "--format") {
      const auto v = value(argv[i]);
      if (!v) return bad_usage(std::string(a) + " needs a value");
      if (a == "--params") o.params = *v;
      if (a == "--config") o.config = *v;
      if (a == "--plugin") o.plugin_name = *v;
      if (a == "--calls" || a == "--seed") {
        const auto n = parse_count(*v);
        if (!n || (a == "--calls" && *n == 0)) return bad_usage(std::string(a) + ": '" + *v + "' is not a count");
        (a == "--calls" ? o.calls : o.seed) = *n;
      }
      if (a == "--format") {
        if (*v != "text" && *v != "json") return bad_usage("--format: 'text' or 'json', not '" + *v + "'");
        o.json = *v == "json";
      }
    } else if (!a.empty() && a[0] == '-') {
      return bad_usage("unknown option '" + std::string(a) + "'");
    } else if (o.plugin.empty()) {
      o.plugin = std::string(a);
    } else {
      return bad_usage("one plugin file only ('" + std::string(a) + "' is a second)");
    }
  }
  if (o.plugin.empty()) return bad_usage("the plugin file is missing");
  if (o.params && o.config) return bad_usage("--params and --config exclude each other (a cell has its parameters)");
  if (!o.plugin_name.empty() && !o.config) return bad_usage("--plugin names a [[plugin]] of --config");
  std::string params_inner;
  if (o.params) {
    std::string p = *o.params;
    const auto first = p.find_first_not_of(" \t\n");
    const auto last = p.find_last_not_of(" \t\n");
    if (first == std::string::npos || p[first] != '{' || p[last] != '}') {
      return bad_usage("--params: a TOML inline table is expected, e.g. '{ distance_m = 0.02 }'");
    }
    params_inner = p.substr(first + 1, last - first - 1);
    if (params_inner.find_first_not_of(" \t\n") == std::string::npos) params_inner.clear();
  }

  std::vector<Check> checks;
  json out{{"plugin", o.plugin.string()}};
  auto finish = [&](int code) {
    bool all = true;
    for (const Check& c : checks) all = all && c.pass;
    const int exit_code = code != sg::cli::kExitOk ? code : (all ? sg::cli::kExitOk : sg::cli::kExitFailure);
    if (o.json) {
      json cs = json::array();
      for (const Check& c : checks) {
        json j{{"name", c.name}, {"pass", c.pass}, {"detail", c.detail}};
        j.update(c.extra);
        cs.push_back(j);
      }
      out["checks"] = cs;
      out["pass"] = exit_code == sg::cli::kExitOk;
      std::cout << out.dump(2) << "\n";
    } else {
      for (const Check& c : checks) {
        std::cout << "  " << (c.pass ? "PASS " : "FAIL ") << c.name << ": " << c.detail << "\n";
      }
      std::cout << (exit_code == sg::cli::kExitOk ? "PASS" : "FAIL") << " " << o.plugin.string() << "\n";
    }
    return exit_code;
  };

  // 1. Load, through the real loader; a cell loads it by its file name.
  std::error_code ec;
  const fs::path file = fs::absolute(o.plugin, ec);
  auto loaded = sg::load_plugin_library(file, file.stem().string());
  if (auto* f = std::get_if<sg::PluginFailure>(&loaded)) {
    checks.push_back({"load", false, std::string(sg::to_string(f->reason)) + ": " + f->message,
                      {{"reason", sg::to_string(f->reason)}}});
    return finish(sg::cli::kExitOk);
  }
  const sg::LoadedPlugin& lib = std::get<sg::LoadedPlugin>(loaded);
  const sg_plugin& d = lib.descriptor();
  {
    json rels = json::array(), params = json::array();
    for (std::uint32_t i = 0; i < d.relation_count; ++i) rels.push_back(d.relations[i].name);
    for (std::uint32_t i = 0; i < d.param_count; ++i) {
      const sg_param_spec& p = d.params[i];
      params.push_back({{"name", p.name}, {"kind", param_kind_name(p.kind)}, {"default_create", p.default_create},
                        {"default_destroy", p.default_destroy}, {"min", p.min}, {"max", p.max},
                        {"help", p.help != nullptr ? p.help : ""}});
    }
    out["abi_version"] = d.abi_version;
    out["host_abi_version"] = SG_PLUGIN_ABI_VERSION;
    out["struct_size"] = d.struct_size;
    out["host_struct_size"] = sizeof(sg_plugin);
    out["name"] = d.name;
    out["version"] = d.version != nullptr ? d.version : "";
    out["kind"] = kind_name(d.kind);
    out["relations"] = rels;
    out["parameters"] = params;
    if (!o.json) {
      std::cout << "plugin     " << lib.file().string() << "\n"
                << "abi        version " << d.abi_version << " (host " << SG_PLUGIN_ABI_VERSION << "), struct "
                << d.struct_size << " bytes (host " << sizeof(sg_plugin) << ")\n"
                << "name       " << d.name << " " << (d.version != nullptr ? d.version : "") << ", "
                << kind_name(d.kind) << "\n"
                << "relations ";
      for (const auto& r : rels) std::cout << " " << r.get<std::string>();
      std::cout << "\nparameters" << (d.param_count == 0 ? " none" : "") << "\n";
      for (std::uint32_t i = 0; i < d.param_count; ++i) {
        const sg_param_spec& p = d.params[i];
        std::cout << "  " << p.name << " (" << param_kind_name(p.kind) << ") create " << fmt(p.default_create)
                  << " destroy " << fmt(p.default_destroy) << " in [" << fmt(p.min) << ", " << fmt(p.max)
                  << "]: " << (p.help != nullptr ? p.help : "") << "\n";
      }
    }
    checks.push_back({"load", true, "ABI " + std::to_string(d.abi_version) + ", descriptor valid"});
  }

  // 2. An instance, through a real CellModel (the config loader's parameter checks, create()).
  sg::Expected<sg::CellConfig> config = sg::Error{""};
  std::string plugin_name = d.name;
  if (o.config) {
    config = sg::load_cell_config(*o.config);
    if (!config) {
      std::cerr << "sg plugin-check: " << config.error().message << "\n";
      return sg::cli::kExitBadInput;
    }
    if (!o.plugin_name.empty()) plugin_name = o.plugin_name;
  } else {
    config = sg::parse_cell_config(generated_cell(lib.file().parent_path(), d.name, params_inner),
                                   "plugin-check cell (--params)");
    if (!config) {
      checks.push_back({"create", false, std::string(sg::to_string(sg::PluginLoadError::kBadParameters)) + ": " +
                                             config.error().message});
      return finish(sg::cli::kExitOk);
    }
  }
  std::vector<fs::path> default_dirs;
  if (const fs::path exe = fs::read_symlink("/proc/self/exe", ec); !ec) {
    default_dirs.push_back(sg::default_plugin_dir_for(exe));
  }
  sg::Expected<sg::CellModel> model = sg::CellModel::build(*config, o.config ? default_dirs : std::vector<fs::path>{});
  if (!model) {
    checks.push_back({"create", false, model.error().message});
    return finish(sg::cli::kExitOk);
  }
  Target target{0, {}, static_cast<sg_plugin_kind>(d.kind)};
  bool found = false;
  for (std::uint32_t i = 0; i < model->plugins().size(); ++i) {
    const sg::LoadedPlugin& p = model->plugins()[i];
    if (p.descriptor().name == plugin_name) {
      found = true;
      target.plugin = i;
      if (fs::canonical(p.file(), ec) != lib.file()) {
        checks.push_back({"create", false, "the cell loads '" + plugin_name + "' from " + p.file().string() +
                                               ", not from " + lib.file().string()});
        return finish(sg::cli::kExitOk);
      }
    }
  }
  if (!found) {
    checks.push_back({"create", false, "the cell has no [[plugin]] '" + plugin_name + "'"});
    return finish(sg::cli::kExitOk);
  }
  for (std::uint32_t i = 0; i < d.relation_count; ++i) target.relations.push_back(i);
  checks.push_back({"create", true, o.params ? "with " + *o.params : (o.config ? "with the cell's parameters" : "with the defaults")});

  // Objects: two of every type of the cell.
  std::vector<GenObject> objects;
  for (const sg::ObjectType& t : model->types()) {
    for (int k = 1; k <= 2 && objects.size() + 1 < model->config().max_objects; ++k) {
      objects.push_back({t.name + "_" + std::to_string(k), t.name, height_of(t)});
    }
  }

  // 3. evaluate, in a child: the parent survives whatever the plugin does.
  void* mem = mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) {
    std::cerr << "sg plugin-check: mmap: " << std::generic_category().message(errno) << "\n";
    return sg::cli::kExitFailure;
  }
  Shared& r = *new (mem) Shared{};
  std::cout.flush();
  const pid_t child = fork();
  if (child < 0) {
    std::cerr << "sg plugin-check: fork: " << std::generic_category().message(errno) << "\n";
    return sg::cli::kExitFailure;
  }
  if (child == 0) {
    drive(*model, target, objects, o.calls, o.seed, r);
    _exit(0);
  }
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  bool hung = false;
  while (true) {
    const pid_t w = waitpid(child, &status, WNOHANG);
    if (w == child) break;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(child, SIGKILL);
      waitpid(child, &status, 0);
      hung = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  const std::string scenes = std::to_string(r.scenes) + " scenes of " + std::to_string(objects.size()) +
                             " objects (" + std::to_string(model->types().size()) + " types)";
  out["calls"] = r.calls;
  out["scenes"] = r.scenes;
  if (hung) {
    checks.push_back({"crash", false, "evaluate did not finish in 300 s; last input: " + input_text(r.current, d),
                      {{"input", input_json(r.current, d)}}});
  } else if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    checks.push_back({"crash",
                      false,
                      std::string("the child died of signal ") + std::to_string(sig) + " (" + signal_text(sig) +
                          ") on " + input_text(r.current, d),
                      {{"signal", sig}, {"signal_name", signal_text(sig)}, {"input", input_json(r.current, d)}}});
  } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || r.finished == 0) {
    checks.push_back({"crash", false, "the child ended with status " + std::to_string(WEXITSTATUS(status)) +
                                          " on " + input_text(r.current, d)});
  } else {
    checks.push_back({"crash", true, "none in " + std::to_string(r.calls) + " calls over " + scenes});
  }
  if (r.finished == 0) return finish(sg::cli::kExitOk);

  if (r.canary_ok == 0) {
    checks.push_back({"allocations", false, "the allocation probe's canary failed: its zeros would mean nothing"});
  } else {
    Check c{"allocations", r.calls_allocating == 0,
            r.calls_allocating == 0
                ? "0 per call"
                : std::to_string(r.calls_allocating) + " of " + std::to_string(r.calls) + " calls allocated (up to " +
                      std::to_string(r.max_allocations_per_call) + " per call), first on " +
                      input_text(r.first_alloc, d),
            {{"allocating_calls", r.calls_allocating}, {"max_per_call", r.max_allocations_per_call}}};
    if (r.calls_allocating > 0) c.extra["input"] = input_json(r.first_alloc, d);
    checks.push_back(c);
  }
  {
    const bool pass = r.nondeterministic == 0 && r.replay_mismatches == 0;
    std::string detail = "each call twice and scene 0 replayed (" + std::to_string(r.replayed) + " calls): same answers";
    json extra{{"differing_calls", r.nondeterministic}, {"replay_mismatches", r.replay_mismatches}};
    if (r.nondeterministic > 0) {
      detail = std::to_string(r.nondeterministic) + " of " + std::to_string(r.calls) +
               " calls answered differently the second time (" + std::to_string(r.nondet_a) + " then " +
               std::to_string(r.nondet_b) + "), first on " + input_text(r.first_nondet, d);
      extra["input"] = input_json(r.first_nondet, d);
    } else if (r.replay_mismatches > 0) {
      detail = std::to_string(r.replay_mismatches) + " of " + std::to_string(r.replayed) +
               " answers changed when scene 0 was replayed, first on " + input_text(r.first_replay_mismatch, d);
      extra["input"] = input_json(r.first_replay_mismatch, d);
    }
    checks.push_back({"determinism", pass, detail, extra});
  }
  {
    Check c{"errors", r.errors == 0 && r.invalid == 0 && r.engine_plugin_errors == 0, "none", {{"errors", r.errors}, {"invalid", r.invalid}}};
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
    checks.push_back(c);
  }
  checks.push_back({"time", true,
                    "p50 " + fmt(r.p50_us) + " us, p99 " + fmt(r.p99_us) + " us, max " + fmt(r.max_us) +
                        " us per call (reported, not judged)",
                    {{"p50_us", r.p50_us}, {"p99_us", r.p99_us}, {"max_us", r.max_us}}});
  return finish(sg::cli::kExitOk);
}

int main(int argc, char** argv) { return sg::cli::guarded_main("sg plugin-check", run_tool, argc, argv); }
