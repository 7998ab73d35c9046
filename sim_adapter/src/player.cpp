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
#include <sstream>
#include <utility>

#include "shape_footprint.hpp"

namespace sg::sim {

namespace {

// Events and frames closer than this are simultaneous: durations that sum to
// 2.0 in decimal may land on 2.0000000000000004 in binary.
constexpr double kTimeEpsilon = 1e-9;
// A released object resting within this of a support top is "on" it; used to
// find what rides on a grasped object.
constexpr double kRestTolerance = 1e-3;
// More frames than this is a typo in a duration or a rate, not a scenario.
constexpr double kMaxFrames = 1e9;

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

std::string plain(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

struct Segment {
  double start = 0;
  double end = 0;
  Eigen::Vector3d p0, p1;
  Eigen::Quaterniond q0, q1;
};

enum class EventKind : std::uint8_t { kAppear, kClose, kOpen };

struct Event {
  double t = 0;
  EventKind kind = EventKind::kAppear;
  std::size_t body = 0;   // the object appearing, or the gripper
  std::size_t order = 0;  // file order among events of equal time
};

struct Body {
  std::size_t type = 0;
  bool is_gripper = false;
  bool present = true;
  // Free objects: the world pose. Grippers: the pose at t = 0.
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  // Carried objects: the carrying gripper and the pose relative to it.
  std::ptrdiff_t carrier = -1;
  Eigen::Vector3d rel_p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rel_q = Eigen::Quaterniond::Identity();
  // Grippers.
  bool closed = false;
  std::ptrdiff_t held = -1;
  std::vector<Segment> segments;  // in time order, not overlapping
};

}  // namespace

struct Player::Impl {
  Scenario scenario;
  std::vector<TypeGeometry> types;
  std::vector<Body> bodies;   // scenario.objects order
  std::vector<Event> events;  // sorted
  std::size_t next_event = 0;
  double end_time = 0;
  std::uint64_t frame_count = 0;
  std::uint64_t next_frame = 0;
  std::vector<std::string> notes;
  std::vector<StepTime> timeline;
  std::mt19937_64 rng;
  std::normal_distribution<double> unit_normal{0.0, 1.0};

  const std::string& id(std::size_t b) const { return scenario.objects[b].id; }
  const TypeGeometry& geometry(std::size_t b) const { return types[bodies[b].type]; }

  void gripper_pose(const Body& g, double t, Eigen::Vector3d& p, Eigen::Quaterniond& q) const {
    const auto after = std::upper_bound(g.segments.begin(), g.segments.end(), t,
                                        [](double time, const Segment& s) { return time < s.start; });
    if (after == g.segments.begin()) {
      p = g.p;
      q = g.q;
      return;
    }
    const Segment& s = *(after - 1);
    if (t >= s.end || s.end <= s.start) {
      p = s.p1;
      q = s.q1;
      return;
    }
    const double f = (t - s.start) / (s.end - s.start);
    p = s.p0 + f * (s.p1 - s.p0);
    q = s.q0.slerp(f, s.q1).normalized();
  }

  void pose_at(std::size_t b, double t, Eigen::Vector3d& p, Eigen::Quaterniond& q) const {
    const Body& body = bodies[b];
    if (body.is_gripper) {
      gripper_pose(body, t, p, q);
    } else if (body.carrier >= 0) {
      Eigen::Vector3d pg;
      Eigen::Quaterniond qg;
      gripper_pose(bodies[static_cast<std::size_t>(body.carrier)], t, pg, qg);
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
    gripper_pose(bodies[gripper], t, pg, qg);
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
    gripper_pose(gripper, t, pg, qg);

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
    if (nearest < 0 || nearest_distance > scenario.grasp_radius) {
      std::string m = "t=" + fmt(t) + " s: " + id(g) + " closes on nothing";
      if (nearest >= 0) {
        m += " (nearest free object: " + id(static_cast<std::size_t>(nearest)) + ", " +
             fmt(nearest_distance) + " m from the tool point; grasp radius " + plain(scenario.grasp_radius) +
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
      std::string m = "t=" + fmt(t) + " s: " + id(g) + " grasps " + id(target) + " with ";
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
    double rest = scenario.table_z;
    for (std::size_t o = 0; o < bodies.size(); ++o) {
      if (o == b || !is_free_object(o)) continue;
      const Footprint other = footprint(geometry(o), bodies[o].p, bodies[o].q);
      if (other.z_min >= fp.z_min) continue;  // not below b
      if (!footprints_overlap(fp, other)) continue;
      rest = std::max(rest, other.z_max);
    }
    body.p.z() += rest - fp.z_min;
  }

  void apply(const Event& e) {
    switch (e.kind) {
      case EventKind::kAppear:
        bodies[e.body].present = true;
        break;
      case EventKind::kClose:
        grasp(e.body, e.t);
        break;
      case EventKind::kOpen:
        release(e.body, e.t);
        break;
    }
  }
};

// ---------------------------------------------------------------------------
// Planning.

namespace {

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}
  void error(std::uint32_t line, const std::string& m) {
    errors_.push_back(file_ + ":" + std::to_string(line) + ": " + m);
  }
  [[nodiscard]] bool failed() const { return !errors_.empty(); }
  [[nodiscard]] std::string message() const {
    std::string out;
    for (const std::string& e : errors_) {
      if (!out.empty()) out += '\n';
      out += e;
    }
    return out;
  }

 private:
  std::string file_;
  std::vector<std::string> errors_;
};

std::string list(const std::vector<std::string_view>& words) {
  std::string out;
  for (const std::string_view w : words) {
    if (!out.empty()) out += ", ";
    out += w;
  }
  return out;
}

}  // namespace

Expected<Player> Player::create(Scenario scenario, std::vector<TypeGeometry> types) {
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.scenario = std::move(scenario);
  s.types = std::move(types);
  const Scenario& sc = s.scenario;
  Checker check(sc.source.string());

  if (!(std::isfinite(sc.rate_hz) && sc.rate_hz > 0)) {
    check.error(1, "the frame rate is " + plain(sc.rate_hz) + " Hz; expected a finite rate > 0");
  }
  if (!(std::isfinite(sc.grasp_radius) && sc.grasp_radius > 0)) {
    check.error(1, "the grasp radius is " + plain(sc.grasp_radius) + " m; expected a finite radius > 0");
  }
  if (!(std::isfinite(sc.noise_pos) && sc.noise_pos >= 0) ||
      !(std::isfinite(sc.noise_rot) && sc.noise_rot >= 0)) {
    check.error(1, "noise sigmas must be finite and >= 0 (got " + plain(sc.noise_pos) + " m, " +
                       plain(sc.noise_rot) + " rad)");
  }
  if (!std::isfinite(sc.table_z)) check.error(1, "table_z must be finite");

  // Objects and their types.
  std::vector<std::string_view> type_names;
  for (const TypeGeometry& t : s.types) type_names.push_back(t.name);
  std::vector<std::string_view> gripper_ids;
  std::vector<std::string_view> object_ids;
  s.bodies.resize(sc.objects.size());
  for (std::size_t i = 0; i < sc.objects.size(); ++i) {
    const ScenarioObject& o = sc.objects[i];
    Body& body = s.bodies[i];
    object_ids.push_back(o.id);
    const auto type =
        std::find_if(s.types.begin(), s.types.end(), [&](const TypeGeometry& t) { return t.name == o.type; });
    if (type == s.types.end()) {
      std::string m = "unknown type '" + o.type + "' for object '" + o.id + "'";
      const std::string_view near = nearest_word(o.type, type_names);
      if (!near.empty()) m += "; did you mean '" + std::string(near) + "'?";
      m += " (the cell " + sc.cell.string() + " defines: " + list(type_names) + ")";
      check.error(o.type_line ? o.type_line : o.line, m);
      continue;
    }
    body.type = static_cast<std::size_t>(type - s.types.begin());
    body.is_gripper = type->is_gripper;
    body.p = o.position;
    body.q = o.orientation;
    body.closed = o.closed;
    body.present = !o.appear_given || o.appear_at <= 0;
    if (o.closed_given && !body.is_gripper) {
      check.error(o.closed_line,
                  "'closed' is given for '" + o.id + "', a " + o.type + "; expected it only on grippers");
    }
    if (body.is_gripper) {
      gripper_ids.push_back(o.id);
      if (o.appear_given && o.appear_at > 0) {
        check.error(o.appear_line,
                    "'appear_at' is given for gripper '" + o.id +
                        "'; grippers are present from t = 0 (expected appear_at on objects only)");
      }
    }
  }
  if (check.failed()) return Error{check.message()};

  // Steps: start times, gripper timelines, events.
  struct GripperTrack {
    double busy_until = 0;
    std::uint32_t busy_line = 0;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
    bool closed = false;
    std::uint32_t flag_line = 0;  // the step that last set the flag
  };
  std::vector<GripperTrack> tracks(s.bodies.size());
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    tracks[i].p = s.bodies[i].p;
    tracks[i].q = s.bodies[i].q;
    tracks[i].closed = s.bodies[i].closed;
    tracks[i].flag_line = sc.objects[i].line;
  }

  double cursor = 0;
  std::size_t order = 0;
  std::uint32_t last_step_line = 1;  // the step that ends last, for messages
  for (const ScenarioStep& step : sc.steps) {
    const double start = step.at ? *step.at : cursor;
    const double end =
        start + (step.action == Action::kMove || step.action == Action::kWait ? step.duration : 0.0);
    cursor = end;
    s.timeline.push_back(StepTime{start, end, step.label});
    if (end > s.end_time) {
      s.end_time = end;
      last_step_line = step.line;
    }

    // Which gripper.
    std::ptrdiff_t g = -1;
    if (!step.gripper.empty()) {
      const auto it = std::find(object_ids.begin(), object_ids.end(), step.gripper);
      if (it == object_ids.end()) {
        std::string m = "unknown gripper '" + step.gripper + "'";
        const std::string_view near = nearest_word(step.gripper, gripper_ids);
        if (!near.empty()) m += "; did you mean '" + std::string(near) + "'?";
        m += gripper_ids.empty() ? std::string(" (the scenario has no gripper)")
                                 : " (the scenario's grippers: " + list(gripper_ids) + ")";
        check.error(step.gripper_line, m);
        continue;
      }
      g = it - object_ids.begin();
      if (!s.bodies[static_cast<std::size_t>(g)].is_gripper) {
        check.error(step.gripper_line, "'" + step.gripper + "' is a " +
                                           sc.objects[static_cast<std::size_t>(g)].type +
                                           ", not a gripper; expected one of: " + list(gripper_ids));
        continue;
      }
    } else if (step.action != Action::kWait) {
      if (gripper_ids.size() == 1) {
        g = std::find(object_ids.begin(), object_ids.end(), gripper_ids[0]) - object_ids.begin();
      } else {
        check.error(
            step.line,
            std::string("'") + to_string(step.action) + "' step names no gripper and the scenario has " +
                (gripper_ids.empty() ? std::string("none")
                                     : std::to_string(gripper_ids.size()) + " (" + list(gripper_ids) + ")") +
                "; expected gripper = \"ID\"");
        continue;
      }
    }
    if (g < 0) continue;  // a wait for nobody in particular
    const auto gi = static_cast<std::size_t>(g);
    GripperTrack& track = tracks[gi];
    if (start + kTimeEpsilon < track.busy_until) {
      check.error(step.line, "this step starts at t = " + plain(start) + " s while " + sc.objects[gi].id +
                                 " is still busy with the step at line " + std::to_string(track.busy_line) +
                                 " until t = " + plain(track.busy_until) +
                                 " s; expected a gripper's steps in time order (start it at >= " +
                                 plain(track.busy_until) + ")");
      continue;
    }
    track.busy_until = end;
    track.busy_line = step.line;

    switch (step.action) {
      case Action::kMove: {
        Segment seg;
        seg.start = start;
        seg.end = end;
        seg.p0 = track.p;
        seg.q0 = track.q;
        seg.p1 = step.position ? *step.position : (step.offset ? track.p + *step.offset : track.p);
        seg.q1 = step.orientation ? *step.orientation : track.q;
        track.p = seg.p1;
        track.q = seg.q1;
        s.bodies[gi].segments.push_back(seg);
        break;
      }
      case Action::kClose:
      case Action::kOpen: {
        const bool closing = step.action == Action::kClose;
        if (track.closed == closing) {
          check.error(step.line, std::string(closing ? "close" : "open") + " of " + sc.objects[gi].id +
                                     ", which is already " + (closing ? "closed" : "open") + " (since line " +
                                     std::to_string(track.flag_line) + "); expected a" +
                                     (closing ? "n open" : " close") + " before it");
          continue;
        }
        track.closed = closing;
        track.flag_line = step.line;
        s.events.push_back({start, closing ? EventKind::kClose : EventKind::kOpen, gi, order++});
        break;
      }
      case Action::kWait:
        break;
    }
  }

  for (std::size_t i = 0; i < sc.objects.size(); ++i) {
    const ScenarioObject& o = sc.objects[i];
    if (!o.appear_given || o.appear_at <= 0) continue;
    if (o.appear_at > s.end_time + kTimeEpsilon) {
      check.error(o.appear_line, "'" + o.id + "' appears at t = " + plain(o.appear_at) +
                                     " s, after the scenario's end (t = " + plain(s.end_time) +
                                     " s); expected appear_at <= the end of the last step");
      continue;
    }
    s.events.push_back({o.appear_at, EventKind::kAppear, i, 0});
  }

  if (std::isfinite(sc.rate_hz) && sc.rate_hz > 0) {
    const double frames = s.end_time * sc.rate_hz;
    if (!(frames < kMaxFrames)) {
      check.error(last_step_line, "the scenario lasts " + plain(s.end_time) + " s: at " + plain(sc.rate_hz) +
                                      " Hz that is " + plain(frames) + " frames; expected fewer than " +
                                      plain(kMaxFrames));
    } else {
      s.frame_count = static_cast<std::uint64_t>(std::floor(frames + 1e-6)) + 1;
    }
  }
  if (check.failed()) return Error{check.message()};

  // Appearances before actions at the same time (a close at t = appear_at
  // can grasp the newcomer); otherwise file order.
  std::stable_sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) {
    if (a.t != b.t) return a.t < b.t;
    if ((a.kind == EventKind::kAppear) != (b.kind == EventKind::kAppear)) return a.kind == EventKind::kAppear;
    return a.order < b.order;
  });
  s.rng.seed(sc.seed);
  return Player(std::move(impl));
}

Player::Player(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Player::Player(Player&&) noexcept = default;
Player& Player::operator=(Player&&) noexcept = default;
Player::~Player() = default;

const Scenario& Player::scenario() const noexcept { return impl_->scenario; }
double Player::end_time() const noexcept { return impl_->end_time; }
std::uint64_t Player::frame_count() const noexcept { return impl_->frame_count; }
std::uint64_t Player::frames_played() const noexcept { return impl_->next_frame; }
bool Player::done() const noexcept { return impl_->next_frame >= impl_->frame_count; }
const std::vector<std::string>& Player::notes() const noexcept { return impl_->notes; }

const std::vector<StepTime>& Player::timeline() const noexcept { return impl_->timeline; }

void Player::next_frame(io::LogFrame& out) {
  Impl& s = *impl_;
  const double t = static_cast<double>(s.next_frame) / s.scenario.rate_hz;
  ++s.next_frame;
  while (s.next_event < s.events.size() && s.events[s.next_event].t <= t + kTimeEpsilon) {
    s.apply(s.events[s.next_event++]);
  }

  const bool noisy = s.scenario.noise_pos > 0 || s.scenario.noise_rot > 0;
  out.t = t;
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
    if (noisy) {
      // Always six draws per object, so that one sigma being zero does not
      // change the other's sequence.
      Eigen::Vector3d dp, rv;
      for (int i = 0; i < 3; ++i) dp[i] = s.unit_normal(s.rng);
      for (int i = 0; i < 3; ++i) rv[i] = s.unit_normal(s.rng);
      p += s.scenario.noise_pos * dp;
      rv *= s.scenario.noise_rot;
      const double angle = rv.norm();
      if (angle > 0) q = (Eigen::Quaterniond(Eigen::AngleAxisd(angle, rv / angle)) * q).normalized();
    }
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign for one rotation: w >= 0
    io::LogObject& o = out.objects[k++];
    o.id = s.scenario.objects[b].id;
    o.type = s.scenario.objects[b].type;
    o.p = {p.x(), p.y(), p.z()};
    o.q = {q.x(), q.y(), q.z(), q.w()};
    o.closed = body.is_gripper ? static_cast<std::int8_t>(body.closed ? 1 : 0) : static_cast<std::int8_t>(-1);
  }
}

}  // namespace sg::sim
