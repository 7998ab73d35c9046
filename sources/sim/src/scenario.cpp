// Scenario TOML -> Scenario. Every problem becomes a "file:line: ..." line;
// the parser goes on after an error so that one run reports them all.

#include "sg/sim/scenario.hpp"

#include "sg/suggest.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <system_error>
#include <utility>

#include <toml++/toml.h>

#include "sg/number_text.hpp"
#include "sg/pose.hpp"

namespace sg::sim {

const char* to_string(Action a) noexcept {
  switch (a) {
    case Action::kMove:
      return "move";
    case Action::kClose:
      return "close";
    case Action::kOpen:
      return "open";
    case Action::kWait:
      return "wait";
  }
  return "?";
}

Eigen::Quaterniond quaternion_from_rpy_deg(double roll, double pitch, double yaw) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw * kDeg, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch * kDeg, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitX());
  return q.normalized();
}

namespace {

std::uint32_t line_of(const toml::node& n) { return n.source().begin.line; }

// "a string", "an integer": for "got ..." in messages.
std::string type_name(const toml::node& n) {
  std::ostringstream s;
  s << n.type();
  const std::string name = s.str();
  const bool vowel = !name.empty() && std::string_view("aeiou").find(name[0]) != std::string_view::npos;
  return (vowel ? "an " : "a ") + name;
}

std::string join(const std::vector<std::string_view>& words) {
  std::string out;
  for (const std::string_view w : words) {
    if (!out.empty()) out += ", ";
    out += w;
  }
  return out;
}

const std::vector<std::string_view> kTopKeys = {"scenario", "object", "step", "mujoco"};
const std::vector<std::string_view> kMujocoKeys = {"timestep", "density", "friction", "grip_force", "physics_only"};
const std::vector<std::string_view> kScenarioKeys = {
    "name", "description", "cell", "rate_hz", "table_z", "grasp_radius", "noise_pos", "noise_rot", "outliers_per_s", "outlier_m", "dropout", "seed"};
const std::vector<std::string_view> kObjectKeys = {"id",     "type",      "p",    "q",       "rpy_deg",
                                                   "closed", "appear_at", "mass", "friction"};
const std::vector<std::string_view> kStepKeys = {"action", "gripper", "label",   "at",      "p",
                                                 "dp",     "q",       "rpy_deg", "duration"};
const std::vector<std::string_view> kActions = {"move", "close", "open", "wait"};

// The keys each action takes, for "does not apply" messages.
const std::vector<std::string_view>& keys_of(Action a) {
  static const std::vector<std::string_view> move = {"action", "gripper", "label",   "at",      "p",
                                                     "dp",     "q",       "rpy_deg", "duration"};
  static const std::vector<std::string_view> instant = {"action", "gripper", "label", "at"};
  static const std::vector<std::string_view> wait = {"action", "gripper", "label", "at", "duration"};
  switch (a) {
    case Action::kMove:
      return move;
    case Action::kClose:
    case Action::kOpen:
      return instant;
    case Action::kWait:
      return wait;
  }
  return move;
}

bool contains(const std::vector<std::string_view>& words, std::string_view w) {
  return std::find(words.begin(), words.end(), w) != words.end();
}

class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  void error(std::uint32_t line, const std::string& message) {
    errors_.push_back({line, file_ + ":" + std::to_string(line) + ": " + message});
  }
  [[nodiscard]] bool failed() const { return !errors_.empty(); }

  // All messages, in line order (toml++ iterates keys alphabetically).
  [[nodiscard]] std::string message() {
    std::stable_sort(errors_.begin(), errors_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string out;
    for (const auto& e : errors_) {
      if (!out.empty()) out += '\n';
      out += e.second;
    }
    return out;
  }

  void check_keys(const toml::table& table, std::string_view where,
                  const std::vector<std::string_view>& known) {
    for (auto&& [key, value] : table) {
      if (contains(known, key.str())) continue;
      std::string m = "unknown key '" + std::string(key.str()) + "' in " + std::string(where);
      const std::string near = nearest_name(key.str(), known);
      if (!near.empty()) m += "; did you mean '" + near + "'?";
      m += " (expected one of: " + join(known) + ")";
      error(key.source().begin.line ? key.source().begin.line : line_of(value), m);
    }
  }

  // A finite number (TOML integer or float). `unit` goes into messages.
  std::optional<double> number(const toml::node& n, const std::string& what, std::string_view unit) {
    double v = 0;
    if (const auto* f = n.as_floating_point()) {
      v = f->get();
    } else if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      error(line_of(n), what + " must be a number (" + std::string(unit) + "), got " + type_name(n));
      return std::nullopt;
    }
    if (!std::isfinite(v)) {
      error(line_of(n),
            what + " is " + number_text(v) + "; expected a finite number (" + std::string(unit) + ")");
      return std::nullopt;
    }
    return v;
  }

  std::optional<double> number_at(const toml::table& t, std::string_view key, std::string_view unit) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    return number(*n, "'" + std::string(key) + "'", unit);
  }

  // A number that must satisfy `ok`; `rule` says what was expected ("> 0").
  template <typename Pred>
  std::optional<double> bounded(const toml::table& t, std::string_view key, std::string_view unit,
                                std::string_view rule, Pred ok) {
    const std::optional<double> v = number_at(t, key, unit);
    if (!v) return std::nullopt;
    if (!ok(*v)) {
      error(line_of(*t.get(key)), "'" + std::string(key) + "' must be " + std::string(rule) + " " +
                                      std::string(unit) + ", got " + number_text(*v));
      return std::nullopt;
    }
    return v;
  }

  std::optional<std::string> string_at(const toml::table& t, std::string_view key) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    if (const auto* s = n->as_string()) return s->get();
    error(line_of(*n), "'" + std::string(key) + "' must be a string, got " + type_name(*n));
    return std::nullopt;
  }

  std::optional<bool> bool_at(const toml::table& t, std::string_view key) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    if (const auto* b = n->as_boolean()) return b->get();
    error(line_of(*n), "'" + std::string(key) + "' must be true or false, got " + type_name(*n));
    return std::nullopt;
  }

  // An array of exactly `size` finite numbers.
  template <std::size_t N>
  std::optional<std::array<double, N>> numbers_at(const toml::table& t, std::string_view key,
                                                  std::string_view form, std::string_view unit) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != N) {
      error(line_of(*n), "'" + std::string(key) + "' must be an array of " + std::to_string(N) + " numbers " +
                             std::string(form) + ", got " +
                             (a ? "an array of " + std::to_string(a->size()) : type_name(*n)));
      return std::nullopt;
    }
    std::array<double, N> out{};
    bool ok = true;
    for (std::size_t i = 0; i < N; ++i) {
      const std::optional<double> v =
          number(*a->get(i), "'" + std::string(key) + "'[" + std::to_string(i) + "]", unit);
      if (v) {
        out[i] = *v;
      } else {
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    return out;
  }

  std::optional<Eigen::Vector3d> position_at(const toml::table& t, std::string_view key) {
    const auto v = numbers_at<3>(t, key, "[x, y, z]", "metres");
    if (!v) return std::nullopt;
    return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  }

  // `q = [x, y, z, w]` or `rpy_deg = [roll, pitch, yaw]`, at most one of them.
  // `present` is set when either was written (even if invalid).
  std::optional<Eigen::Quaterniond> orientation_at(const toml::table& t, bool& present) {
    const toml::node* qn = t.get("q");
    const toml::node* rn = t.get("rpy_deg");
    present = qn != nullptr || rn != nullptr;
    if (qn != nullptr && rn != nullptr) {
      error(line_of(*rn), "both 'q' and 'rpy_deg' are given; expected one orientation, not two");
      return std::nullopt;
    }
    if (qn != nullptr) {
      const auto v = numbers_at<4>(t, "q", "[x, y, z, w]", "a unit quaternion");
      if (!v) return std::nullopt;
      const Eigen::Quaterniond q((*v)[3], (*v)[0], (*v)[1], (*v)[2]);  // Eigen: w first
      const double norm = q.norm();
      if (norm < 1e-12) {
        error(line_of(*qn), "'q' has zero norm; expected a unit quaternion [x, y, z, w], e.g. [0, 0, 0, 1]");
        return std::nullopt;
      }
      if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
        error(line_of(*qn), "'q' has norm " + number_text(norm) +
                                "; expected a unit quaternion [x, y, z, w] (norm 1 within " +
                                number_text(kQuaternionNormTolerance) + ")");
        return std::nullopt;
      }
      return q.normalized();
    }
    if (rn != nullptr) {
      const auto v = numbers_at<3>(t, "rpy_deg", "[roll, pitch, yaw]", "degrees");
      if (!v) return std::nullopt;
      return quaternion_from_rpy_deg((*v)[0], (*v)[1], (*v)[2]);
    }
    return std::nullopt;
  }

  const toml::table* table_array_entry(const toml::node& n, std::string_view name) {
    const toml::table* t = n.as_table();
    if (t == nullptr) {
      error(line_of(n), "each '" + std::string(name) + "' entry must be a table ([[" + std::string(name) +
                            "]]), got " + type_name(n));
    }
    return t;
  }

  void parse_scenario_table(const toml::table& t, const std::filesystem::path& base, Scenario& out) {
    check_keys(t, "[scenario]", kScenarioKeys);
    if (auto v = string_at(t, "name")) out.name = *v;
    if (auto v = string_at(t, "description")) out.description = *v;
    if (auto v = string_at(t, "cell")) {
      out.cell_line = line_of(*t.get("cell"));
      if (v->empty()) {
        error(out.cell_line, "'cell' is empty; expected the path of a cell config, relative to this file");
      } else {
        out.cell = base / *v;
      }
    }
    if (auto v = bounded(t, "rate_hz", "Hz", "> 0", [](double x) { return x > 0; })) out.rate_hz = *v;
    if (auto v = number_at(t, "table_z", "metres")) out.table_z = *v;
    if (auto v = bounded(t, "grasp_radius", "metres", "> 0", [](double x) { return x > 0; })) {
      out.grasp_radius = *v;
    }
    if (auto v = bounded(t, "noise_pos", "metres", ">= 0", [](double x) { return x >= 0; }))
      out.noise_pos = *v;
    if (auto v = bounded(t, "noise_rot", "radians", ">= 0", [](double x) { return x >= 0; }))
      out.noise_rot = *v;
    if (auto v = bounded(t, "outliers_per_s", "per second", ">= 0", [](double x) { return x >= 0; }))
      out.outliers_per_s = *v;
    if (auto v = bounded(t, "outlier_m", "metres", ">= 0", [](double x) { return x >= 0; })) out.outlier_m = *v;
    if (auto v = bounded(t, "dropout", "a fraction", "in [0, 1)", [](double x) { return x >= 0 && x < 1; }))
      out.dropout = *v;
    if (const toml::node* n = t.get("seed")) {
      const auto* i = n->as_integer();
      if (i == nullptr || i->get() < 0) {
        error(line_of(*n),
              "'seed' must be an integer >= 0, got " + (i ? std::to_string(i->get()) : type_name(*n)));
      } else {
        out.seed = static_cast<std::uint64_t>(i->get());
      }
    }
  }

  void parse_object(const toml::table& t, Scenario& out) {
    check_keys(t, "[[object]]", kObjectKeys);
    ScenarioObject o;
    o.line = line_of(t);
    bool ok = true;

    if (!t.contains("id")) {
      error(o.line, "[[object]] has no 'id'; expected id = \"NAME\" (e.g. \"cube_1\")");
      ok = false;
    } else if (auto v = string_at(t, "id")) {
      const std::uint32_t line = line_of(*t.get("id"));
      if (v->empty()) {
        error(line, "'id' is empty; expected a name such as \"cube_1\"");
        ok = false;
      } else if (v->size() > kMaxIdLength) {
        error(line, "'id' is " + std::to_string(v->size()) + " bytes long; expected at most " +
                        std::to_string(kMaxIdLength));
        ok = false;
      } else {
        // Against every id seen, valid entry or not, so that a duplicate
        // is reported even when its first entry had another error.
        for (const auto& [seen, seen_line] : seen_ids_) {
          if (seen == *v) {
            error(line, "duplicate object id '" + *v + "' (first defined at line " +
                            std::to_string(seen_line) + "); expected ids to be unique");
            ok = false;
            break;
          }
        }
        seen_ids_.emplace_back(*v, o.line);
        o.id = *v;
      }
    } else {
      ok = false;
    }

    if (!t.contains("type")) {
      error(o.line,
            "[[object]] has no 'type'; expected type = \"TYPE\", a type of the cell config (e.g. \"cube\")");
      ok = false;
    } else if (auto v = string_at(t, "type")) {
      o.type = *v;
      o.type_line = line_of(*t.get("type"));
    } else {
      ok = false;
    }

    if (!t.contains("p")) {
      error(o.line, "[[object]] has no 'p'; expected p = [x, y, z], the bounding-box centre in metres");
      ok = false;
    } else if (auto v = position_at(t, "p")) {
      o.position = *v;
    } else {
      ok = false;
    }

    bool orientation_given = false;
    if (auto q = orientation_at(t, orientation_given)) {
      o.orientation = *q;
    } else if (orientation_given) {
      ok = false;
    }

    if (t.contains("closed")) {
      if (auto v = bool_at(t, "closed")) {
        o.closed = *v;
        o.closed_given = true;
        o.closed_line = line_of(*t.get("closed"));
      } else {
        ok = false;
      }
    }
    if (t.contains("appear_at")) {
      if (auto v = bounded(t, "appear_at", "seconds", ">= 0", [](double x) { return x >= 0; })) {
        o.appear_at = *v;
        o.appear_given = true;
        o.appear_line = line_of(*t.get("appear_at"));
      } else {
        ok = false;
      }
    }
    if (t.contains("mass")) {
      if (auto v = bounded(t, "mass", "kg", "> 0", [](double x) { return x > 0; })) {
        o.mass = *v;
      } else {
        ok = false;
      }
    }
    if (t.contains("friction")) {
      if (auto v = bounded(t, "friction", "(a coefficient)", "> 0", [](double x) { return x > 0; })) {
        o.friction = *v;
      } else {
        ok = false;
      }
    }
    if (ok) out.objects.push_back(std::move(o));
  }

  void parse_mujoco_table(const toml::table& t, MujocoSettings& out) {
    check_keys(t, "[mujoco]", kMujocoKeys);
    out.line = line_of(t);
    if (auto v = bounded(t, "timestep", "seconds", "in (0, 0.01]", [](double x) { return x > 0 && x <= 0.01; })) {
      out.timestep = *v;
    }
    if (auto v = bounded(t, "density", "kg/m^3", "> 0", [](double x) { return x > 0; })) out.density = *v;
    if (auto v = bounded(t, "friction", "(a coefficient)", "> 0", [](double x) { return x > 0; })) {
      out.friction = *v;
    }
    if (auto v = bounded(t, "grip_force", "N", "> 0", [](double x) { return x > 0; })) out.grip_force = *v;
    if (auto v = bool_at(t, "physics_only")) {
      out.physics_only = *v;
      out.physics_only_line = line_of(*t.get("physics_only"));
    }
  }

  void parse_step(const toml::table& t, Scenario& out) {
    check_keys(t, "[[step]]", kStepKeys);
    ScenarioStep s;
    s.line = line_of(t);

    if (!t.contains("action")) {
      error(s.line, "[[step]] has no 'action'; expected action = one of: " + join(kActions));
      return;
    }
    const std::optional<std::string> action = string_at(t, "action");
    if (!action) return;
    const std::uint32_t action_line = line_of(*t.get("action"));
    if (*action == "move") {
      s.action = Action::kMove;
    } else if (*action == "close") {
      s.action = Action::kClose;
    } else if (*action == "open") {
      s.action = Action::kOpen;
    } else if (*action == "wait") {
      s.action = Action::kWait;
    } else {
      std::string m = "unknown action '" + *action + "'";
      const std::string near = nearest_name(*action, kActions);
      if (!near.empty()) m += "; did you mean '" + near + "'?";
      m += " (expected one of: " + join(kActions) + ")";
      error(action_line, m);
      return;
    }
    const std::string action_name = to_string(s.action);

    // Keys that exist but do not apply to this action.
    bool ok = true;
    for (auto&& [key, value] : t) {
      if (!contains(kStepKeys, key.str()) || contains(keys_of(s.action), key.str())) continue;
      std::string m = "'" + std::string(key.str()) + "' does not apply to a '" + action_name + "' step";
      if (s.action == Action::kClose || s.action == Action::kOpen) {
        m += " (it is instantaneous: hold with a following wait step)";
      }
      m += "; a '" + action_name + "' step takes: " + join(keys_of(s.action));
      error(line_of(value), m);
      ok = false;
    }

    if (t.contains("gripper")) {
      if (auto v = string_at(t, "gripper")) {
        s.gripper = *v;
        s.gripper_line = line_of(*t.get("gripper"));
        if (v->empty()) {
          error(s.gripper_line, "'gripper' is empty; expected the id of a gripper object");
          ok = false;
        }
      } else {
        ok = false;
      }
    }
    if (t.contains("label")) {
      if (auto v = string_at(t, "label")) {
        s.label = *v;
      } else {
        ok = false;
      }
    }
    if (t.contains("at")) {
      if (auto v = bounded(t, "at", "seconds", ">= 0", [](double x) { return x >= 0; })) {
        s.at = *v;
      } else {
        ok = false;
      }
    }

    if (s.action == Action::kMove || s.action == Action::kWait) {
      if (!t.contains("duration")) {
        error(s.line, "'" + action_name + "' step has no 'duration'; expected duration = SECONDS (>= 0)");
        ok = false;
      } else if (auto v = bounded(t, "duration", "seconds", ">= 0", [](double x) { return x >= 0; })) {
        s.duration = *v;
      } else {
        ok = false;
      }
    }

    if (s.action == Action::kMove) {
      if (t.contains("p") && t.contains("dp")) {
        error(line_of(*t.get("dp")),
              "both 'p' and 'dp' are given; expected one target position, absolute (p) or relative (dp)");
        ok = false;
      } else if (t.contains("p")) {
        if (auto v = position_at(t, "p")) {
          s.position = *v;
        } else {
          ok = false;
        }
      } else if (t.contains("dp")) {
        if (auto v = position_at(t, "dp")) {
          s.offset = *v;
        } else {
          ok = false;
        }
      }
      bool orientation_given = false;
      if (auto q = orientation_at(t, orientation_given)) {
        s.orientation = *q;
      } else if (orientation_given) {
        ok = false;
      }
      if (!t.contains("p") && !t.contains("dp") && !orientation_given) {
        error(s.line,
              "'move' step has no target; expected p = [x, y, z] or dp = [dx, dy, dz], "
              "and/or q = [x, y, z, w] or rpy_deg = [roll, pitch, yaw]");
        ok = false;
      }
    }
    if (ok) out.steps.push_back(std::move(s));
  }

  void parse_document(const toml::table& root, const std::filesystem::path& source, Scenario& out) {
    check_keys(root, "the scenario file (top level)", kTopKeys);
    const std::filesystem::path base = source.parent_path();
    out.cell = base / std::string(kDefaultCell);

    if (const toml::node* n = root.get("scenario")) {
      if (const toml::table* t = n->as_table()) {
        parse_scenario_table(*t, base, out);
      } else {
        error(line_of(*n), "'scenario' must be a table ([scenario]), got " + type_name(*n));
      }
    }

    if (const toml::node* n = root.get("mujoco")) {
      if (const toml::table* t = n->as_table()) {
        parse_mujoco_table(*t, out.mujoco);
      } else {
        error(line_of(*n), "'mujoco' must be a table ([mujoco]), got " + type_name(*n));
      }
    }

    const toml::node* objects = root.get("object");
    if (objects == nullptr) {
      error(1, "no [[object]] entries; expected at least one object (id, type, p)");
    } else if (const toml::array* a = objects->as_array()) {
      for (const toml::node& n : *a) {
        if (const toml::table* t = table_array_entry(n, "object")) parse_object(*t, out);
      }
    } else {
      error(line_of(*objects),
            "'object' must be an array of tables ([[object]]), got " + type_name(*objects));
    }

    if (const toml::node* steps = root.get("step")) {
      if (const toml::array* a = steps->as_array()) {
        for (const toml::node& n : *a) {
          if (const toml::table* t = table_array_entry(n, "step")) parse_step(*t, out);
        }
      } else {
        error(line_of(*steps), "'step' must be an array of tables ([[step]]), got " + type_name(*steps));
      }
    }
  }

 private:
  std::string file_;
  std::vector<std::pair<std::uint32_t, std::string>> errors_;
  std::vector<std::pair<std::string, std::uint32_t>> seen_ids_;  // object ids and their lines
};

}  // namespace

Expected<Scenario> parse_scenario(std::string_view text, const std::filesystem::path& source_name) {
  const std::string file = source_name.string();
  Parser parser(file);
  Scenario out;
  out.source = source_name;
  out.name = source_name.stem().string();
  try {
    const toml::table root = toml::parse(text, std::string_view(file));
    parser.parse_document(root, source_name, out);
  } catch (const toml::parse_error& e) {
    parser.error(e.source().begin.line, "TOML syntax error: " + std::string(e.description()));
  }
  if (parser.failed()) return Error{parser.message()};
  return out;
}

Expected<Scenario> load_scenario(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    return Error{file.string() + ": is a directory; expected a scenario file (TOML)"};
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    return Error{file.string() + ": cannot open the scenario file (" + std::generic_category().message(errno) +
                 "); expected a readable TOML file"};
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    return Error{file.string() + ": cannot read the scenario file (" + std::generic_category().message(errno) + ")"};
  return parse_scenario(text.str(), file);
}

}  // namespace sg::sim
