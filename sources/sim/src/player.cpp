// The scenario player: plan at create(), then an event-driven kinematic
// simulation sampled at the frame times.
//
// Time model. A gripper's pose is a pure function of time (its planned
// segments), so a close or open is evaluated at its own event time, not at
// the frame that follows it. Free objects are static between events; carried
// ones are the gripper's pose composed with their fixed relative transform.

#include "sg/sim/player.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <utility>

#include "sg/number_text.hpp"
#include "shape_footprint.hpp"

namespace sg::sim {

namespace {

// A released object resting within this of a support top is "on" it; used to
// find what rides on a grasped object.
constexpr double kRestTolerance = 1e-3;

struct Body {
  bool is_gripper = false;
  bool present = true;
  // Free objects: the world pose. Grippers: the pose at t = 0 (unused: the
  // plan gives their pose at any time).
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  // Carried objects: the carrying gripper and the pose relative to it.
  std::ptrdiff_t carrier = -1;
  Eigen::Vector3d rel_p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rel_q = Eigen::Quaterniond::Identity();
  // Grippers.
  bool closed = false;
  std::ptrdiff_t held = -1;
};

}  // namespace

struct Player::Impl {
  explicit Impl(Plan p)
      : plan(std::move(p)),
        noise(plan.scenario()) {}

  Plan plan;
  MeasurementNoise noise;
  std::vector<Body> bodies;  // scenario.objects order
  std::size_t next_event = 0;
  std::uint64_t next_frame = 0;
  std::vector<std::string> notes;
  std::string error;  // never set: the kinematic player cannot fail

  const Scenario& scenario() const { return plan.scenario(); }
  const std::string& id(std::size_t b) const { return scenario().objects[b].id; }
  const ObjectShape& geometry(std::size_t b) const { return plan.geometry(b); }

  void gripper_pose(std::size_t g, double t, Eigen::Vector3d& p, Eigen::Quaterniond& q) const {
    plan.tool_pose(g, t, p, q);
  }

  void pose_at(std::size_t b, double t, Eigen::Vector3d& p, Eigen::Quaterniond& q) const {
    const Body& body = bodies[b];
    if (body.is_gripper) {
      gripper_pose(b, t, p, q);
    } else if (body.carrier >= 0) {
      Eigen::Vector3d pg;
      Eigen::Quaterniond qg;
      gripper_pose(static_cast<std::size_t>(body.carrier), t, pg, qg);
      p = pg + qg * body.rel_p;
      q = (qg * body.rel_q).normalized();
    } else {
      p = body.p;
      q = body.q;
    }
  }

  bool is_free_object(std::size_t b) const {
    const Body& body = bodies[b];
    return body.present && !body.is_gripper && body.carrier < 0;
  }

  void attach(std::size_t b, std::size_t gripper, double t) {
    Eigen::Vector3d pg;
    Eigen::Quaterniond qg;
    gripper_pose(gripper, t, pg, qg);
    Body& body = bodies[b];
    const Eigen::Quaterniond inv = qg.conjugate();
    body.rel_p = inv * (body.p - pg);
    body.rel_q = (inv * body.q).normalized();
    body.carrier = static_cast<std::ptrdiff_t>(gripper);
  }

  void grasp(std::size_t g, double t) {
    Body& gripper = bodies[g];
    gripper.closed = true;
    Eigen::Vector3d pg;
    Eigen::Quaterniond qg;
    gripper_pose(g, t, pg, qg);

    std::ptrdiff_t nearest = -1;
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (!is_free_object(b)) continue;
      const double d = (bodies[b].p - pg).norm();
      if (d < nearest_distance) {
        nearest_distance = d;
        nearest = static_cast<std::ptrdiff_t>(b);
      }
    }
    if (nearest < 0 || nearest_distance > scenario().grasp_radius) {
      std::string m = "t=" + sg::fixed_text(t, 3) + " s: " + id(g) + " closes on nothing";
      if (nearest >= 0) {
        m += " (nearest free object: " + id(static_cast<std::size_t>(nearest)) + ", " +
             sg::fixed_text(nearest_distance, 3) + " m from the tool point; grasp radius " + sg::number_text(scenario().grasp_radius) +
             " m)";
      }
      notes.push_back(m);
      return;
    }
    const auto target = static_cast<std::size_t>(nearest);
    attach(target, g, t);
    gripper.held = nearest;

    // Whatever rests on the grasped object rides along (transitively).
    std::vector<std::size_t> carried{target};
    std::vector<std::string> riders;
    for (std::size_t i = 0; i < carried.size(); ++i) {
      const std::size_t below = carried[i];
      const Footprint below_fp = footprint(geometry(below), bodies[below].p, bodies[below].q);
      for (std::size_t b = 0; b < bodies.size(); ++b) {
        if (!is_free_object(b)) continue;
        const VerticalExtent e = vertical_extent(geometry(b), bodies[b].p, bodies[b].q);
        if (std::abs(e.z_min - below_fp.z_max) > kRestTolerance) continue;
        if (!footprints_overlap(footprint(geometry(b), bodies[b].p, bodies[b].q), below_fp)) continue;
        attach(b, g, t);
        carried.push_back(b);
        riders.push_back(id(b));
      }
    }
    if (!riders.empty()) {
      std::string m = "t=" + sg::fixed_text(t, 3) + " s: " + id(g) + " grasps " + id(target) + " with ";
      for (std::size_t i = 0; i < riders.size(); ++i) m += (i ? ", " : "") + riders[i];
      m += " resting on it: carried along";
      notes.push_back(m);
    }
  }

  void release(std::size_t g, double t) {
    Body& gripper = bodies[g];
    gripper.closed = false;
    gripper.held = -1;
    std::vector<std::size_t> released;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (bodies[b].carrier != static_cast<std::ptrdiff_t>(g)) continue;
      pose_at(b, t, bodies[b].p, bodies[b].q);
      bodies[b].carrier = -1;
      released.push_back(b);
    }
    // Lowest first, so that a carried stack settles bottom-up.
    std::vector<double> bottom(bodies.size(), 0.0);
    for (const std::size_t b : released) {
      bottom[b] = vertical_extent(geometry(b), bodies[b].p, bodies[b].q).z_min;
    }
    std::stable_sort(released.begin(), released.end(),
                     [&](std::size_t a, std::size_t b) { return bottom[a] < bottom[b]; });
    for (const std::size_t b : released) settle(b);
  }

  // Drops b straight down onto the highest top under its footprint among the
  // objects that reach lower than it does (a support), or onto the table.
  // An object released slightly into its support is lifted onto it.
  void settle(std::size_t b) {
    Body& body = bodies[b];
    const Footprint fp = footprint(geometry(b), body.p, body.q);
    double rest = scenario().table_z;
    for (std::size_t o = 0; o < bodies.size(); ++o) {
      if (o == b || !is_free_object(o)) continue;
      const Footprint other = footprint(geometry(o), bodies[o].p, bodies[o].q);
      if (other.z_min >= fp.z_min) continue;  // not below b
      if (!footprints_overlap(fp, other)) continue;
      rest = std::max(rest, other.z_max);
    }
    body.p.z() += rest - fp.z_min;
  }

  void apply(const PlanEvent& e) {
    switch (e.kind) {
      case PlanEventKind::kAppear:
        bodies[e.object].present = true;
        break;
      case PlanEventKind::kClose:
        grasp(e.object, e.t);
        break;
      case PlanEventKind::kOpen:
        release(e.object, e.t);
        break;
    }
  }
};

Expected<Player> Player::create(Scenario scenario, std::vector<ObjectShape> types) {
  Expected<Plan> plan = Plan::create(std::move(scenario), std::move(types));
  if (!plan) return plan.error();
  return create(std::move(plan).value());
}

Player Player::create(Plan plan) {
  auto impl = std::make_unique<Impl>(std::move(plan));
  Impl& s = *impl;
  const Scenario& sc = s.plan.scenario();
  s.bodies.resize(sc.objects.size());
  for (std::size_t i = 0; i < sc.objects.size(); ++i) {
    const PlannedObject& planned = s.plan.objects()[i];
    Body& body = s.bodies[i];
    body.is_gripper = planned.is_gripper;
    body.present = planned.present_at_start;
    body.p = sc.objects[i].position;
    body.q = sc.objects[i].orientation;
    body.closed = sc.objects[i].closed;
  }
  return Player(std::move(impl));
}

Player::Player(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Player::Player(Player&&) noexcept = default;
Player& Player::operator=(Player&&) noexcept = default;
Player::~Player() = default;

const Scenario& Player::scenario() const noexcept { return impl_->scenario(); }
const Plan& Player::plan() const noexcept { return impl_->plan; }
double Player::end_time() const noexcept { return impl_->plan.end_time(); }
std::uint64_t Player::frame_count() const noexcept { return impl_->plan.frame_count(); }
std::uint64_t Player::frames_played() const noexcept { return impl_->next_frame; }
bool Player::done() const noexcept { return impl_->next_frame >= impl_->plan.frame_count(); }
const std::vector<std::string>& Player::notes() const noexcept { return impl_->notes; }
const std::string& Player::error() const noexcept { return impl_->error; }
const std::vector<StepTime>& Player::timeline() const noexcept { return impl_->plan.timeline(); }

bool Player::next_frame(io::LogFrame& out) {
  Impl& s = *impl_;
  const std::uint64_t frame = s.next_frame++;
  const double t = s.plan.frame_time(frame);
  const std::vector<PlanEvent>& events = s.plan.events();
  while (s.next_event < events.size() && events[s.next_event].t <= t + kTimeEpsilon) {
    s.apply(events[s.next_event++]);
  }

  out.t_ns = s.plan.frame_time_ns(frame);  // exact: written as it is
  out.line = 0;
  std::size_t n = 0;
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    if (s.bodies[b].present) ++n;
  }
  out.objects.resize(n);
  std::size_t k = 0;
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    const Body& body = s.bodies[b];
    if (!body.present) continue;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
    s.pose_at(b, t, p, q);
    if (!s.noise.apply(p, q)) continue;  // missing from this frame
    write_log_object(out.objects[k++], s.scenario().objects[b], p, q,
                     body.is_gripper ? static_cast<std::int8_t>(body.closed ? 1 : 0) : static_cast<std::int8_t>(-1));
  }
  out.objects.resize(k);
  return true;
}

}  // namespace sg::sim
