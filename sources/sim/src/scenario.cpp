// Scenario TOML -> Scenario, on the reader layer (sg/config/toml_reader.hpp).
// Every problem becomes a "file:line: ..." line; the parser goes on after an
// error so that one run reports them all.

#include "sg/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "sg/config/toml_reader.hpp"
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

using config::field_of;
using config::index_of;
using config::join;
using config::line_of;
using config::Range;
using config::TomlReader;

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
  explicit Parser(TomlReader& reader) : r_(reader) {}

  void parse_document(const toml::table& root, const std::filesystem::path& source, Scenario& out) {
    r_.check_keys(root, "", kTopKeys);
    const std::filesystem::path base = source.parent_path();
    out.cell = base / std::string(kDefaultCell);
    if (const toml::node* n = root.get("scenario")) {
      if (const toml::table* t = r_.table(*n, "scenario")) parse_scenario_table(*t, base, out);
    }
    if (const toml::node* n = root.get("mujoco")) {
      if (const toml::table* t = r_.table(*n, "mujoco")) parse_mujoco_table(*t, out.mujoco);
    }
    const toml::node* objects = root.get("object");
    if (objects == nullptr) {
      r_.error(1, "object", "missing: at least one [[object]] table (id, type, p)");
    } else if (const toml::array* a = r_.tables(*objects, "object")) {
      for (std::size_t i = 0; i < a->size(); ++i) parse_object(*(*a)[i].as_table(), index_of("object", i), out);
    }
    if (const toml::node* steps = root.get("step")) {
      if (const toml::array* a = r_.tables(*steps, "step")) {
        for (std::size_t i = 0; i < a->size(); ++i) parse_step(*(*a)[i].as_table(), index_of("step", i), out);
      }
    }
  }

 private:
  // t[key] into `out` if written: false if it was written wrong (reported).
  bool read_number(const toml::table& t, std::string_view prefix, std::string_view key, double& out,
                   const Range& range = {}, std::string_view unit = {}) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return true;
    const std::optional<double> v = r_.number(*n, field_of(prefix, key), range, unit);
    if (v) out = *v;
    return v.has_value();
  }

  bool read_string(const toml::table& t, std::string_view prefix, std::string_view key, std::string& out) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return true;
    std::optional<std::string> v = r_.string(*n, field_of(prefix, key));
    if (v) out = std::move(*v);
    return v.has_value();
  }

  // An array of N finite numbers, `form` for messages ("[x, y, z] in metres").
  template <std::size_t N>
  std::optional<std::array<double, N>> numbers(const toml::node& n, const std::string& field, std::string_view form) {
    const toml::array* a = r_.array(n, field, N, form);
    if (a == nullptr) return std::nullopt;
    std::array<double, N> out{};
    bool ok = true;
    for (std::size_t i = 0; i < N; ++i) {
      const std::optional<double> v = r_.number(*a->get(i), index_of(field, i));
      if (v) out[i] = *v;
      ok = ok && v.has_value();
    }
    if (!ok) return std::nullopt;
    return out;
  }

  std::optional<Eigen::Vector3d> position_at(const toml::table& t, std::string_view prefix, std::string_view key) {
    const auto v = numbers<3>(*t.get(key), field_of(prefix, key), "[x, y, z] in metres");
    if (!v) return std::nullopt;
    return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  }

  std::optional<Eigen::Quaterniond> quaternion(const toml::node& n, const std::string& field) {
    const auto v = numbers<4>(n, field, "[x, y, z, w], a unit quaternion");
    if (!v) return std::nullopt;
    const Eigen::Quaterniond q((*v)[3], (*v)[0], (*v)[1], (*v)[2]);  // Eigen: w first
    const double norm = q.norm();
    if (norm < 1e-12) {
      r_.error(n, "", "'q' has zero norm; expected a unit quaternion [x, y, z, w], e.g. [0, 0, 0, 1]");
      return std::nullopt;
    }
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      r_.error(n, "", "'q' has norm " + number_text(norm) + "; expected a unit quaternion [x, y, z, w] (norm 1 within " +
                          number_text(kQuaternionNormTolerance) + ")");
      return std::nullopt;
    }
    return q.normalized();
  }

  // `q = [x, y, z, w]` or `rpy_deg = [roll, pitch, yaw]`, at most one of them.
  // `present` is set when either was written (even if invalid).
  std::optional<Eigen::Quaterniond> orientation_at(const toml::table& t, std::string_view prefix, bool& present) {
    const toml::node* qn = t.get("q");
    const toml::node* rn = t.get("rpy_deg");
    present = qn != nullptr || rn != nullptr;
    if (qn != nullptr && rn != nullptr) {
      r_.error(*rn, "", "both 'q' and 'rpy_deg' are given; expected one orientation, not two");
      return std::nullopt;
    }
    if (qn != nullptr) return quaternion(*qn, field_of(prefix, "q"));
    if (rn == nullptr) return std::nullopt;
    const auto v = numbers<3>(*rn, field_of(prefix, "rpy_deg"), "[roll, pitch, yaw] in degrees");
    if (!v) return std::nullopt;
    return quaternion_from_rpy_deg((*v)[0], (*v)[1], (*v)[2]);
  }

  void parse_scenario_table(const toml::table& t, const std::filesystem::path& base, Scenario& out) {
    const std::string_view at = "scenario";
    r_.check_keys(t, at, kScenarioKeys);
    read_string(t, at, "name", out.name);
    read_string(t, at, "description", out.description);
    std::string cell;
    if (t.contains("cell") && read_string(t, at, "cell", cell)) {
      out.cell_line = line_of(*t.get("cell"));
      if (cell.empty()) {
        r_.error(out.cell_line, "", "'cell' is empty; expected the path of a cell config, relative to this file");
      } else {
        out.cell = base / cell;
      }
    }
    read_number(t, at, "rate_hz", out.rate_hz, Range::above(0), "Hz");
    read_number(t, at, "table_z", out.table_z, {}, "metres");
    read_number(t, at, "grasp_radius", out.grasp_radius, Range::above(0), "metres");
    read_number(t, at, "noise_pos", out.noise_pos, Range::at_least(0), "metres");
    read_number(t, at, "noise_rot", out.noise_rot, Range::at_least(0), "radians");
    read_number(t, at, "outliers_per_s", out.outliers_per_s, Range::at_least(0), "per second");
    read_number(t, at, "outlier_m", out.outlier_m, Range::at_least(0), "metres");
    read_number(t, at, "dropout", out.dropout, Range{0, 1, false, true});
    if (const toml::node* n = t.get("seed")) {
      if (auto v = r_.integer(*n, "scenario.seed", Range::at_least(0))) out.seed = static_cast<std::uint64_t>(*v);
    }
  }

  // The id: present, 1 to kMaxIdLength bytes, unique.
  bool parse_object_id(const toml::table& t, const std::string& at, ScenarioObject& o) {
    const toml::node* n = r_.required(t, at, "id", "the object's name, e.g. id = \"cube_1\"");
    std::optional<std::string> id = n != nullptr ? r_.string(*n, at + ".id") : std::nullopt;
    if (!id) return false;
    const std::uint32_t line = line_of(*n);
    if (id->empty()) {
      r_.error(line, "", "'id' is empty; expected a name such as \"cube_1\"");
      return false;
    }
    if (id->size() > kMaxIdLength) {
      r_.error(line, "", "'id' is " + std::to_string(id->size()) + " bytes long; expected at most " +
                             std::to_string(kMaxIdLength));
      return false;
    }
    // Against every id seen, valid entry or not, so that a duplicate is
    // reported even when its first entry had another error.
    const auto seen = std::find_if(seen_ids_.begin(), seen_ids_.end(), [&](const auto& s) { return s.first == *id; });
    if (seen != seen_ids_.end()) {
      r_.error(line, "", "duplicate object id '" + *id + "' (first defined at line " + std::to_string(seen->second) +
                             "); expected ids to be unique");
      return false;
    }
    seen_ids_.emplace_back(*id, o.line);
    o.id = std::move(*id);
    return true;
  }

  // type, p, and the orientation: what every object has.
  bool parse_object_place(const toml::table& t, const std::string& at, ScenarioObject& o) {
    bool ok = true;
    if (const toml::node* n = r_.required(t, at, "type", "a type of the cell config, e.g. type = \"cube\"")) {
      std::optional<std::string> type = r_.string(*n, at + ".type");
      if (type) {
        o.type = std::move(*type);
        o.type_line = line_of(*n);
      }
      ok = type.has_value();
    } else {
      ok = false;
    }
    if (r_.required(t, at, "p", "the bounding-box centre [x, y, z] in metres") != nullptr) {
      const std::optional<Eigen::Vector3d> p = position_at(t, at, "p");
      if (p) o.position = *p;
      ok = ok && p.has_value();
    } else {
      ok = false;
    }
    bool orientation_given = false;
    if (auto q = orientation_at(t, at, orientation_given)) {
      o.orientation = *q;
    } else if (orientation_given) {
      ok = false;
    }
    return ok;
  }

  void parse_object(const toml::table& t, const std::string& at, Scenario& out) {
    r_.check_keys(t, at, kObjectKeys);
    ScenarioObject o;
    o.line = line_of(t);
    bool ok = parse_object_id(t, at, o);
    ok = parse_object_place(t, at, o) && ok;
    if (const toml::node* n = t.get("closed")) {
      const std::optional<bool> v = r_.boolean(*n, at + ".closed");
      if (v) {
        o.closed = *v;
        o.closed_given = true;
        o.closed_line = line_of(*n);
      }
      ok = ok && v.has_value();
    }
    if (t.contains("appear_at")) {
      o.appear_given = read_number(t, at, "appear_at", o.appear_at, Range::at_least(0), "seconds");
      o.appear_line = line_of(*t.get("appear_at"));
      ok = ok && o.appear_given;
    }
    double value = 0;
    if (t.contains("mass")) {
      const bool read = read_number(t, at, "mass", value, Range::above(0), "kg");
      if (read) o.mass = value;
      ok = ok && read;
    }
    if (t.contains("friction")) {
      const bool read = read_number(t, at, "friction", value, Range::above(0));
      if (read) o.friction = value;
      ok = ok && read;
    }
    if (ok) out.objects.push_back(std::move(o));
  }

  void parse_mujoco_table(const toml::table& t, MujocoSettings& out) {
    r_.check_keys(t, "mujoco", kMujocoKeys);
    out.line = line_of(t);
    read_number(t, "mujoco", "timestep", out.timestep, Range{0, 0.01, true, false}, "seconds");
    read_number(t, "mujoco", "density", out.density, Range::above(0), "kg/m^3");
    read_number(t, "mujoco", "friction", out.friction, Range::above(0));
    read_number(t, "mujoco", "grip_force", out.grip_force, Range::above(0), "N");
    if (const toml::node* n = t.get("physics_only")) {
      if (const std::optional<bool> v = r_.boolean(*n, "mujoco.physics_only")) {
        out.physics_only = *v;
        out.physics_only_line = line_of(*n);
      }
    }
  }

  // Keys that exist but do not apply to the step's action.
  bool check_step_keys(const toml::table& t, Action action) {
    const std::string name = to_string(action);
    bool ok = true;
    for (auto&& [key, value] : t) {
      if (!contains(kStepKeys, key.str()) || contains(keys_of(action), key.str())) continue;
      std::string m = "'" + std::string(key.str()) + "' does not apply to a '" + name + "' step";
      if (action == Action::kClose || action == Action::kOpen) {
        m += " (it is instantaneous: hold with a following wait step)";
      }
      m += "; a '" + name + "' step takes: " + join(keys_of(action));
      r_.error(value, "", m);
      ok = false;
    }
    return ok;
  }

  // gripper, label, at: what every step may have.
  bool parse_step_common(const toml::table& t, const std::string& at, ScenarioStep& s) {
    bool ok = read_string(t, at, "gripper", s.gripper);
    if (ok && t.contains("gripper")) {
      s.gripper_line = line_of(*t.get("gripper"));
      if (s.gripper.empty()) {
        r_.error(s.gripper_line, "", "'gripper' is empty; expected the id of a gripper object");
        ok = false;
      }
    }
    ok = read_string(t, at, "label", s.label) && ok;
    if (t.contains("at")) {
      double start = 0;
      const bool read = read_number(t, at, "at", start, Range::at_least(0), "seconds");
      if (read) s.at = start;
      ok = ok && read;
    }
    if (s.action == Action::kMove || s.action == Action::kWait) {
      const std::string needs = "a '" + std::string(to_string(s.action)) + "' step needs it (seconds, >= 0)";
      ok = r_.required(t, at, "duration", needs) != nullptr &&
           read_number(t, at, "duration", s.duration, Range::at_least(0), "seconds") && ok;
    }
    return ok;
  }

  // A move's target: p or dp, and/or an orientation.
  bool parse_move_target(const toml::table& t, const std::string& at, ScenarioStep& s) {
    bool ok = true;
    if (t.contains("p") && t.contains("dp")) {
      r_.error(*t.get("dp"), "", "both 'p' and 'dp' are given; expected one target position, absolute (p) or relative (dp)");
      ok = false;
    } else if (t.contains("p")) {
      s.position = position_at(t, at, "p");
      ok = s.position.has_value();
    } else if (t.contains("dp")) {
      s.offset = position_at(t, at, "dp");
      ok = s.offset.has_value();
    }
    bool orientation_given = false;
    s.orientation = orientation_at(t, at, orientation_given);
    ok = ok && (s.orientation.has_value() || !orientation_given);
    if (!t.contains("p") && !t.contains("dp") && !orientation_given) {
      r_.error(s.line, "",
               "'move' step has no target; expected p = [x, y, z] or dp = [dx, dy, dz], "
               "and/or q = [x, y, z, w] or rpy_deg = [roll, pitch, yaw]");
      ok = false;
    }
    return ok;
  }

  void parse_step(const toml::table& t, const std::string& at, Scenario& out) {
    r_.check_keys(t, at, kStepKeys);
    ScenarioStep s;
    s.line = line_of(t);
    const toml::node* action_node = r_.required(t, at, "action", "one of: " + join(kActions));
    const std::optional<std::string> action =
        action_node != nullptr ? r_.choice(*action_node, at + ".action", "action", kActions) : std::nullopt;
    if (!action) return;
    const auto named = std::find(kActions.begin(), kActions.end(), *action) - kActions.begin();
    constexpr Action kInOrder[] = {Action::kMove, Action::kClose, Action::kOpen, Action::kWait};
    s.action = kInOrder[named];
    bool ok = check_step_keys(t, s.action);
    ok = parse_step_common(t, at, s) && ok;
    if (s.action == Action::kMove) ok = parse_move_target(t, at, s) && ok;
    if (ok) out.steps.push_back(std::move(s));
  }

  TomlReader& r_;
  std::vector<std::pair<std::string, std::uint32_t>> seen_ids_;  // object ids and their lines
};

}  // namespace

Expected<Scenario> parse_scenario(std::string_view text, const std::filesystem::path& source_name) {
  TomlReader reader(source_name, config::ErrorPolicy::kCollect);
  Scenario out;
  out.source = source_name;
  out.name = source_name.stem().string();
  if (const std::optional<toml::table> root = reader.parse(text)) {
    Parser(reader).parse_document(*root, source_name, out);
  }
  if (reader.failed()) return Error{reader.message()};
  return out;
}

Expected<Scenario> load_scenario(const std::filesystem::path& file) {
  const Expected<std::string> text = config::read_toml_file(file, "the scenario file");
  if (!text) return text.error();
  return parse_scenario(*text, file);
}

}  // namespace sg::sim
