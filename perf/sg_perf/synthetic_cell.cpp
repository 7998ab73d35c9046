#include "synthetic_cell.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "thesis_cell_text.hpp"

namespace sg::perf {
namespace {

// Cycles per phase of a pick and place. The carrying phases (lift, carry,
// lower) move the carried object by at least 5 mm a step, past the change
// threshold, so that each of their steps is one changed object.
constexpr std::uint32_t kApproachSteps = 10;
constexpr std::uint32_t kDescendSteps = 5;
constexpr std::uint32_t kCloseSteps = 2;
constexpr std::uint32_t kLiftSteps = 8;
constexpr std::uint32_t kCarrySteps = 16;
constexpr std::uint32_t kLowerSteps = 8;
constexpr std::uint32_t kOpenSteps = 2;
constexpr std::uint32_t kRetreatSteps = 5;
constexpr int kSourceRadius = 4;  // cells: a gripper works near where it is
constexpr int kTargetRadius = 3;
constexpr int kTries = 32;

std::array<double, 4> multiply(const std::array<double, 4>& a, const std::array<double, 4>& b) noexcept {
  // Hamilton product, [x, y, z, w].
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

std::array<double, 4> yaw_quaternion(double yaw) noexcept {
  return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
}

std::array<double, 3> lerp(const std::array<double, 3>& a, const std::array<double, 3>& b, double s) noexcept {
  return {a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + (b[2] - a[2]) * s};
}

// Replaces the TOML section `[name]` (up to the next header) by `body`.
bool replace_section(std::string& text, const std::string& name, const std::string& body) {
  const std::string header = "\n[" + name + "]";
  const std::size_t begin = text.find(header);
  if (begin == std::string::npos) return false;
  std::size_t end = text.find("\n[", begin + header.size());
  if (end == std::string::npos) end = text.size();
  text.replace(begin, end - begin, "\n[" + name + "]\n" + body);
  return true;
}

}  // namespace

std::uint32_t gripper_count(const SceneOptions& scene) noexcept {
  return std::max<std::uint32_t>(1, (scene.objects + scene.objects_per_gripper / 2) / scene.objects_per_gripper);
}

Expected<std::string> synthetic_cell_config(const SceneOptions& scene) {
  std::string text = kThesisCellText;
  const std::uint64_t bodies = std::uint64_t{scene.objects} + gripper_count(scene);
  std::ostringstream capacity;
  capacity << "# sized by sg-perf for " << scene.objects << " objects and " << gripper_count(scene)
           << " grippers\nobjects = " << bodies + 16 << "\ntriplets = " << 8 * bodies + 256 << "\n";
  if (!replace_section(text, "capacity", capacity.str())) {
    return Error{"sg-perf: the embedded thesis cell has no [capacity] section"};
  }
  // Its actions file is named relative to config/, which a synthetic cell
  // is not in; the engine does not read it.
  if (const std::size_t at = text.find("\nactions = "); at != std::string::npos) {
    text.erase(at, text.find('\n', at + 1) - at);
  }
  if (scene.immediate) {
    // Off: no noise declared (the pose filter runs for declared noise only),
    // no dwell.
    replace_section(text, "noise", "");
    replace_section(text, "dwell", "");
  }
  if (scene.close_to_m > 0) {
    const std::size_t plugin = text.find("name = \"close_to\"");
    const std::size_t line = plugin == std::string::npos ? plugin : text.find("\ndistance_m", plugin);
    if (line == std::string::npos) return Error{"sg-perf: the embedded thesis cell has no close_to distance_m"};
    const std::size_t eol = text.find('\n', line + 1);
    std::ostringstream value;
    value << "\ndistance_m = { create = " << scene.close_to_m << ", destroy = " << 1.5 * scene.close_to_m << " }";
    text.replace(line, eol - line, value.str());
  }
  return text;
}

SyntheticCell::SyntheticCell(const SceneOptions& options, double cube_height, double cone_height)
    : options_(options),
      cube_height_(cube_height),
      travel_z_(kMaxHeight * std::max(cube_height, cone_height) + 0.15),
      rng_(options.seed) {
  const std::uint32_t n = options.objects;
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // Types: an exact share of cones, in a shuffled order.
  bodies_.resize(n);
  const auto cones = static_cast<std::uint32_t>(std::lround(options.cone_fraction * n));
  for (std::uint32_t i = 0; i < n; ++i) bodies_[i].cone = i < cones;
  std::shuffle(bodies_.begin(), bodies_.end(), rng_);
  std::uint32_t cube_number = 0, cone_number = 0;
  ids_.reserve(n + sg::perf::gripper_count(options));
  for (Body& b : bodies_) {
    b.height = b.cone ? cone_height : cube_height;
    b.q = yaw_quaternion((unit(rng_) - 0.5) * std::numbers::pi / 2);
    ids_.push_back(b.cone ? "cone_" + std::to_string(++cone_number) : "cube_" + std::to_string(++cube_number));
  }

  // Towers of 1-3: cubes below, a cone only on top (nothing is on top of a cone).
  std::vector<std::vector<std::uint32_t>> towers;
  std::vector<std::uint32_t> cube_list, cone_list;
  for (std::uint32_t i = 0; i < n; ++i) (bodies_[i].cone ? cone_list : cube_list).push_back(i);
  while (!cube_list.empty() || !cone_list.empty()) {
    std::vector<std::uint32_t> tower;
    const auto height = static_cast<std::uint32_t>(1 + rng_() % kMaxHeight);
    while (tower.size() + 1 < height && !cube_list.empty()) {
      tower.push_back(cube_list.back());
      cube_list.pop_back();
    }
    const bool cone_on_top = !cone_list.empty() && (cube_list.empty() || unit(rng_) < options.cone_fraction * 2);
    std::vector<std::uint32_t>& top = cone_on_top ? cone_list : cube_list;
    if (!top.empty()) {
      tower.push_back(top.back());
      top.pop_back();
    }
    towers.push_back(std::move(tower));
  }
  towers_ = static_cast<std::uint32_t>(towers.size());

  // The grid: towers and free spots in rows, the free spots spread at random.
  const std::uint32_t grippers = sg::perf::gripper_count(options);
  const std::uint32_t free_spots = std::max<std::uint32_t>(2, towers_ / 4 + grippers);
  const std::uint32_t cells = towers_ + free_spots;
  grid_width_ = static_cast<std::uint32_t>(std::ceil(std::sqrt(static_cast<double>(cells))));
  std::vector<std::uint32_t> order(cells);
  for (std::uint32_t i = 0; i < cells; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng_);
  cells_.resize(cells);
  for (std::uint32_t c = 0; c < cells; ++c) {
    const std::uint32_t row = c / grid_width_, column = c % grid_width_;
    cells_[c].x = column * options.spacing_m;
    cells_[c].y = row * options.spacing_m;
  }
  for (std::uint32_t t = 0; t < towers_; ++t) {
    Cell& cell = cells_[order[t]];
    double z = 0;
    for (const std::uint32_t i : towers[t]) {
      Body& b = bodies_[i];
      b.base = {cell.x, cell.y, z + b.height / 2};
      z += b.height;
      cell.stack[cell.height++] = i;
    }
  }

  grippers_.resize(grippers);
  for (std::uint32_t g = 0; g < grippers; ++g) {
    Gripper& gr = grippers_[g];
    gr.at_cell = static_cast<std::uint32_t>((std::uint64_t{g} * cells + cells / 2) / grippers) % cells;
    gr.position = hover(gr.at_cell);
    ids_.push_back("gripper_" + std::to_string(g + 1));
  }

  nudge_order_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) nudge_order_[i] = i;
  samples_.resize(n + grippers);
}

std::array<double, 3> SyntheticCell::body_position(std::uint32_t i) const noexcept {
  const Body& b = bodies_[i];
  return {b.base[0] + (b.nudged ? options_.nudge_m : 0.0), b.base[1], b.base[2]};
}

std::array<double, 3> SyntheticCell::hover(std::uint32_t cell) const noexcept {
  return {cells_[cell].x, cells_[cell].y, travel_z_};
}

double SyntheticCell::stack_top(std::uint32_t cell) const noexcept {
  double z = 0;
  for (std::uint32_t k = 0; k < cells_[cell].height; ++k) z += bodies_[cells_[cell].stack[k]].height;
  return z;
}

std::uint32_t SyntheticCell::random_cell_near(std::uint32_t cell, int radius) noexcept {
  const auto width = static_cast<int>(grid_width_);
  const auto rows = static_cast<int>((cells_.size() + grid_width_ - 1) / grid_width_);
  const int span = 2 * radius + 1;
  const int x = std::clamp(static_cast<int>(cell % grid_width_) + static_cast<int>(rng_() % span) - radius, 0, width - 1);
  const int y = std::clamp(static_cast<int>(cell / grid_width_) + static_cast<int>(rng_() % span) - radius, 0, rows - 1);
  const auto c = static_cast<std::uint32_t>(y * width + x);
  return c < cells_.size() ? c : kNone;
}

bool SyntheticCell::choose_task(Gripper& g) noexcept {
  std::uint32_t source = kNone, target = kNone;
  for (int i = 0; i < kTries && source == kNone; ++i) {
    const std::uint32_t c = random_cell_near(g.at_cell, kSourceRadius);
    if (c != kNone && !cells_[c].reserved && cells_[c].height > 0) source = c;
  }
  if (source == kNone) return false;
  for (int i = 0; i < kTries && target == kNone; ++i) {
    const std::uint32_t c = random_cell_near(source, kTargetRadius);
    if (c == kNone || c == source || cells_[c].reserved) continue;
    const Cell& cell = cells_[c];
    if (cell.height == 0 || (cell.height < kMaxHeight && !bodies_[cell.stack[cell.height - 1]].cone)) target = c;
  }
  if (target == kNone) return false;
  cells_[source].reserved = cells_[target].reserved = true;
  g.source = source;
  g.target = target;
  const std::uint32_t top = cells_[source].stack[cells_[source].height - 1];
  const std::array<double, 3> p = body_position(top);
  begin(g, Phase::kApproach, {p[0], p[1], travel_z_}, kApproachSteps);
  return true;
}

void SyntheticCell::begin(Gripper& g, Phase phase, std::array<double, 3> to, std::uint32_t steps) noexcept {
  g.phase = phase;
  g.step = 0;
  g.steps = steps;
  g.from = g.position;
  g.to = to;
}

void SyntheticCell::end_phase(Gripper& g) noexcept {
  switch (g.phase) {
    case Phase::kApproach: {
      const Cell& source = cells_[g.source];
      begin(g, Phase::kDescend, body_position(source.stack[source.height - 1]), kDescendSteps);
      break;
    }
    case Phase::kDescend: begin(g, Phase::kClose, g.position, kCloseSteps); break;
    case Phase::kClose: {
      Cell& source = cells_[g.source];
      g.carried = source.stack[--source.height];
      bodies_[g.carried].carried = true;
      begin(g, Phase::kLift, {g.position[0], g.position[1], travel_z_}, kLiftSteps);
      break;
    }
    case Phase::kLift: begin(g, Phase::kCarry, hover(g.target), kCarrySteps); break;
    case Phase::kCarry: {
      const Cell& target = cells_[g.target];
      begin(g, Phase::kLower, {target.x, target.y, stack_top(g.target) + bodies_[g.carried].height / 2},
            kLowerSteps);
      break;
    }
    case Phase::kLower: {
      Body& b = bodies_[g.carried];
      b.carried = false;
      b.nudged = false;
      b.base = g.position;
      Cell& target = cells_[g.target];
      target.stack[target.height++] = g.carried;
      g.carried = kNone;
      begin(g, Phase::kOpen, g.position, kOpenSteps);
      break;
    }
    case Phase::kOpen: begin(g, Phase::kRetreat, hover(g.target), kRetreatSteps); break;
    case Phase::kRetreat:
      cells_[g.source].reserved = cells_[g.target].reserved = false;
      g.at_cell = g.target;
      g.source = g.target = kNone;
      g.phase = Phase::kIdle;
      ++placements_;
      break;
    case Phase::kIdle: break;
  }
}

void SyntheticCell::advance(Gripper& g) noexcept {
  ++g.step;
  const std::array<double, 3> before = g.position;
  const bool closed_before = g.closed;
  g.position = lerp(g.from, g.to, static_cast<double>(g.step) / g.steps);
  if (g.phase == Phase::kClose) g.closed = true;
  if (g.phase == Phase::kOpen) g.closed = false;
  if (g.carried != kNone) {
    bodies_[g.carried].base = g.position;
    bodies_[g.carried].moved_cycle = cycle_;
    ++moved_last_;
    ++carried_last_;
  }
  if (g.position != before || g.closed != closed_before) g.moved_cycle = cycle_;
  if (g.step >= g.steps) end_phase(g);
}

void SyntheticCell::nudge(std::uint32_t count) noexcept {
  // A partial Fisher-Yates shuffle: `count` distinct objects at random, the
  // ones a gripper is about to touch or holds left alone.
  const auto n = static_cast<std::uint32_t>(nudge_order_.size());
  std::uint32_t done = 0;
  for (std::uint32_t k = 0; k < n && done < count; ++k) {
    const std::uint32_t pick = k + static_cast<std::uint32_t>(rng_() % (n - k));
    std::swap(nudge_order_[k], nudge_order_[pick]);
    Body& b = bodies_[nudge_order_[k]];
    if (b.carried || b.moved_cycle == cycle_) continue;
    b.nudged = !b.nudged;
    b.moved_cycle = cycle_;
    ++done;
    ++moved_last_;
  }
}

void SyntheticCell::write_sample(std::size_t k, std::uint32_t id_index, std::string_view type,
                                 std::array<double, 3> p, std::array<double, 4> q, std::int8_t closed) noexcept {
  if (options_.noise_pos_m > 0) {
    for (double& v : p) v += options_.noise_pos_m * gauss_(rng_);
  }
  if (options_.noise_rot_rad > 0) {
    const std::array<double, 3> w = {options_.noise_rot_rad * gauss_(rng_), options_.noise_rot_rad * gauss_(rng_),
                                     options_.noise_rot_rad * gauss_(rng_)};
    const double angle = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (angle > 0) {
      const double s = std::sin(angle / 2) / angle;
      q = multiply({w[0] * s, w[1] * s, w[2] * s, std::cos(angle / 2)}, q);
    }
  }
  PoseSample& sample = samples_[k];
  sample.id = ids_[id_index];
  sample.type = type;  // a literal: static storage
  sample.position = p;
  sample.orientation = q;
  sample.closed = closed;
}

void SyntheticCell::publish() noexcept {
  // Delta frames carry what moved (and, under noise, everything: a noisy
  // source reports every pose anew).
  const bool all = options_.frame == FrameContent::kFull || cycle_ == 1 || options_.noise_pos_m > 0 ||
                   options_.noise_rot_rad > 0;
  const auto n = static_cast<std::uint32_t>(bodies_.size());
  std::size_t k = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (all || bodies_[i].moved_cycle == cycle_) {
      write_sample(k++, i, bodies_[i].cone ? "cone" : "cube", body_position(i), bodies_[i].q, -1);
    }
  }
  for (std::uint32_t g = 0; g < grippers_.size(); ++g) {
    const Gripper& gr = grippers_[g];
    if (all || gr.moved_cycle == cycle_) {
      write_sample(k++, n + g, "gripper", gr.position, {0, 0, 0, 1}, static_cast<std::int8_t>(gr.closed ? 1 : 0));
    }
  }
  frame_size_ = k;
}

PoseFrame SyntheticCell::next_frame(std::int64_t t_ns) noexcept {
  ++cycle_;
  moved_last_ = carried_last_ = 0;
  if (cycle_ > 1) {
    const double wanted = options_.moving_fraction * static_cast<double>(bodies_.size());
    budget_ = std::min(budget_ + wanted, wanted + static_cast<double>(grippers_.size()) + 1);
    for (Gripper& g : grippers_) {
      if (g.phase == Phase::kIdle) {
        choose_task(g);
        continue;
      }
      const bool carrying = g.phase == Phase::kLift || g.phase == Phase::kCarry || g.phase == Phase::kLower;
      if (carrying) {
        if (budget_ < 1) continue;  // the gripper waits: the moving fraction is the budget
        budget_ -= 1;
      }
      advance(g);
    }
    const auto nudges = static_cast<std::uint32_t>(std::max(0.0, std::floor(budget_)));
    const std::uint32_t before = moved_last_;
    nudge(nudges);
    budget_ -= moved_last_ - before;
  }
  publish();
  return PoseFrame{t_ns, std::span<const PoseSample>(samples_.data(), frame_size_)};
}

}  // namespace sg::perf
