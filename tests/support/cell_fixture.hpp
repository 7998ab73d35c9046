// A cell for tests: the thesis cell (or a variant of its TOML), the built
// plugins, a SceneState, and helpers to write frames and read the graph as
// strings. Not real-time code.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sg/cell_model.hpp"
#include "thesis_text.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace sg::test {


inline std::filesystem::path plugin_dir() { return SG_PLUGIN_DIR_FOR_TESTS; }

// [x, y, z, w] from roll, pitch, yaw in degrees (rotations about x, y, z).
inline std::array<double, 4> rpy_deg(double roll, double pitch, double yaw) {
  const double k = std::numbers::pi / 180.0;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw * k, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch * k, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll * k, Eigen::Vector3d::UnitX());
  return {q.x(), q.y(), q.z(), q.w()};
}

struct Obj {
  std::string id;
  std::string type;
  std::array<double, 3> p{};
  std::array<double, 4> q{0, 0, 0, 1};
  std::int8_t closed = -1;
};

inline Obj cube(std::string id, double x, double y, double z, std::array<double, 4> q = {0, 0, 0, 1}) {
  return Obj{std::move(id), "cube", {x, y, z}, q, -1};
}
inline Obj cone(std::string id, double x, double y, double z, std::array<double, 4> q = {0, 0, 0, 1}) {
  return Obj{std::move(id), "cone", {x, y, z}, q, -1};
}
inline Obj gripper(std::string id, double x, double y, double z, bool closed) {
  return Obj{std::move(id), "gripper", {x, y, z}, {0, 0, 0, 1}, static_cast<std::int8_t>(closed ? 1 : 0)};
}

inline Expected<CellModel> build_model(const std::string& toml) {
  Expected<CellConfig> config = parse_cell_config(toml, source_config_dir() / "test_cell.toml");
  if (!config) return config.error();
  const std::filesystem::path dirs[] = {plugin_dir()};
  return CellModel::build(*config, dirs);
}

// The thesis cell with its rules decided at once (immediate_thesis_text()),
// built once per test process and shared by the tests that only read it.
inline const CellModel& immediate_thesis_model() {
  static const CellModel model = [] {
    Expected<CellModel> m = build_model(immediate_thesis_text());
    if (!m) throw std::runtime_error(m.error().message);
    return std::move(*m);
  }();
  return model;
}

class Cell {
 public:
  // `patch` is appended to the thesis cell's TOML text, or replaces it when
  // `replace` is set.
  // The thesis cell's rules decided at once (immediate_thesis_text()).
  explicit Cell(const std::string& patch = {}, bool replace = false) {
    const std::string text = replace ? patch : immediate_thesis_text() + "\n" + patch;
    Expected<CellModel> m = build_model(text);
    if (!m) throw std::runtime_error(m.error().message);
    model_ = std::make_unique<CellModel>(std::move(m).value());
    state_ = std::make_unique<SceneState>(*model_);
  }

  StepResult step(const std::vector<Obj>& objects, std::int64_t t_ns = 0) { return step(objects, {}, t_ns); }

  // A frame that also lists ids leaving the cell.
  StepResult step(const std::vector<Obj>& objects, const std::vector<std::string>& leaving, std::int64_t t_ns = 0) {
    samples_.clear();
    for (const Obj& o : objects) samples_.push_back(PoseSample{o.id, o.type, o.p, o.q, o.closed});
    leaving_.assign(leaving.begin(), leaving.end());
    last_ = sg::step(*state_, PoseFrame{t_ns, samples_, leaving_});
    return last_;
  }

  // "cube_1 upright" for attributes, "cube_1 on_top_of cube_2" for relations.
  [[nodiscard]] std::set<std::string> graph() const {
    std::vector<Triplet> all;
    state_->snapshot(all);
    std::set<std::string> out;
    for (const Triplet& t : all) out.insert(name(t));
    return out;
  }

  [[nodiscard]] std::string name(const Triplet& t) const {
    std::string s = std::string(state_->object_id(t.subject)) + " " + model_->relation(t.relation).name;
    if (t.subject != t.object) s += " " + std::string(state_->object_id(t.object));
    return s;
  }

  [[nodiscard]] std::set<std::string> names(std::span<const Triplet> list) const {
    std::set<std::string> out;
    for (const Triplet& t : list) out.insert(name(t));
    return out;
  }

  [[nodiscard]] const CellModel& model() const { return *model_; }
  [[nodiscard]] SceneState& state() { return *state_; }

 private:
  std::unique_ptr<CellModel> model_;
  std::unique_ptr<SceneState> state_;
  std::vector<PoseSample> samples_;
  std::vector<std::string_view> leaving_;
  StepResult last_;
};

}  // namespace sg::test
