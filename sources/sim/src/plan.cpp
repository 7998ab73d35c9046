// The plan both sg-sim backends play: scenario checks against the cell's
// types, every gripper's segments, the events in time order; the noise and
// the pose-log object both write.

#include "sg/number_text.hpp"
#include "sg/suggest.hpp"
#include "sg/sim/plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace sg::sim {

namespace {

// More frames than this is a typo in a duration or a rate, not a scenario.
constexpr double kMaxFrames = 1e9;

// round(k · 1e9 / rate_hz) in integers, exactly: a double rate is m · 2^e
// for integers m (odd) and e. k <= kMaxFrames, so k · 1e9 < 2^60.
std::int64_t exact_frame_time_ns(std::uint64_t k, double rate_hz) noexcept {
  constexpr std::uint64_t kNsPerSecond = 1'000'000'000;
  constexpr std::uint64_t kLargest = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  if (k == 0 || !(rate_hz > 0) || !std::isfinite(rate_hz)) return 0;
  const std::uint64_t numerator = k * kNsPerSecond;
  int exponent = 0;
  const double fraction = std::frexp(rate_hz, &exponent);  // in [0.5, 1): 53 bits of mantissa
  auto m = static_cast<std::uint64_t>(std::ldexp(fraction, 53));
  int e = exponent - 53;
  while ((m & 1) == 0) {
    m >>= 1;
    ++e;
  }
  std::uint64_t q = 0;
  std::uint64_t r = 0;
  std::uint64_t divisor = m;
  if (e >= 0) {
    // A rate of 2^63 Hz or more puts every frame within a nanosecond of 0.
    if (e >= 63 || (m >> (63 - e)) != 0) return 0;
    divisor = m << e;
    q = numerator / divisor;
    r = numerator % divisor;
  } else {
    // numerator · 2^-e / m by long division, one bit of 2^-e at a time
    // (r < m < 2^53: no overflow).
    q = numerator / m;
    r = numerator % m;
    for (int i = 0; i < -e; ++i) {
      if (q > kLargest / 2) return std::numeric_limits<std::int64_t>::max();  // far beyond Plan's limits
      q *= 2;
      r *= 2;
      if (r >= m) {
        ++q;
        r -= m;
      }
    }
  }
  if (r >= divisor - r) ++q;  // the nearest, a tie up
  return q > kLargest ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(q);
}

}  // namespace

std::int64_t Plan::frame_time_ns(std::uint64_t k) const noexcept { return exact_frame_time_ns(k, scenario_.rate_hz); }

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

Expected<Plan> Plan::create(Scenario scenario, std::vector<ObjectShape> types) {
  Plan s;
  s.scenario_ = std::move(scenario);
  s.types_ = std::move(types);
  const Scenario& sc = s.scenario_;
  Checker check(sc.source.string());

  if (!(std::isfinite(sc.rate_hz) && sc.rate_hz > 0)) {
    check.error(1, "the frame rate is " + sg::number_text(sc.rate_hz) + " Hz; expected a finite rate > 0");
  }
  if (!(std::isfinite(sc.grasp_radius) && sc.grasp_radius > 0)) {
    check.error(1, "the grasp radius is " + sg::number_text(sc.grasp_radius) + " m; expected a finite radius > 0");
  }
  if (!(std::isfinite(sc.noise_pos) && sc.noise_pos >= 0) ||
      !(std::isfinite(sc.noise_rot) && sc.noise_rot >= 0)) {
    check.error(1, "noise sigmas must be finite and >= 0 (got " + sg::number_text(sc.noise_pos) + " m, " +
                       sg::number_text(sc.noise_rot) + " rad)");
  }
  if (!std::isfinite(sc.table_z)) check.error(1, "table_z must be finite");

  // Objects and their types.
  std::vector<std::string_view> type_names;
  for (const ObjectShape& t : s.types_) type_names.push_back(t.name);
  std::vector<std::string_view> gripper_ids;
  std::vector<std::string_view> object_ids;
  s.objects_.resize(sc.objects.size());
  for (std::size_t i = 0; i < sc.objects.size(); ++i) {
    const ScenarioObject& o = sc.objects[i];
    PlannedObject& body = s.objects_[i];
    object_ids.push_back(o.id);
    const auto type =
        std::find_if(s.types_.begin(), s.types_.end(), [&](const ObjectShape& t) { return t.name == o.type; });
    if (type == s.types_.end()) {
      std::string m = "unknown type '" + o.type + "' for object '" + o.id + "'";
      const std::string near = nearest_name(o.type, type_names);
      if (!near.empty()) m += "; did you mean '" + near + "'?";
      m += " (the cell " + sc.cell.string() + " defines: " + list(type_names) + ")";
      check.error(o.type_line ? o.type_line : o.line, m);
      continue;
    }
    body.type = static_cast<std::size_t>(type - s.types_.begin());
    body.is_gripper = type->is_gripper;
    body.present_at_start = !o.appear_given || o.appear_at <= 0;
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
  std::vector<GripperTrack> tracks(s.objects_.size());
  for (std::size_t i = 0; i < s.objects_.size(); ++i) {
    tracks[i].p = sc.objects[i].position;
    tracks[i].q = sc.objects[i].orientation;
    tracks[i].closed = sc.objects[i].closed;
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
    s.timeline_.push_back(StepTime{start, end, step.label});
    if (end > s.end_time_) {
      s.end_time_ = end;
      last_step_line = step.line;
    }

    // Which gripper.
    std::ptrdiff_t g = -1;
    if (!step.gripper.empty()) {
      const auto it = std::find(object_ids.begin(), object_ids.end(), step.gripper);
      if (it == object_ids.end()) {
        std::string m = "unknown gripper '" + step.gripper + "'";
        const std::string near = nearest_name(step.gripper, gripper_ids);
        if (!near.empty()) m += "; did you mean '" + near + "'?";
        m += gripper_ids.empty() ? std::string(" (the scenario has no gripper)")
                                 : " (the scenario's grippers: " + list(gripper_ids) + ")";
        check.error(step.gripper_line, m);
        continue;
      }
      g = it - object_ids.begin();
      if (!s.objects_[static_cast<std::size_t>(g)].is_gripper) {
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
      check.error(step.line, "this step starts at t = " + sg::number_text(start) + " s while " + sc.objects[gi].id +
                                 " is still busy with the step at line " + std::to_string(track.busy_line) +
                                 " until t = " + sg::number_text(track.busy_until) +
                                 " s; expected a gripper's steps in time order (start it at >= " +
                                 sg::number_text(track.busy_until) + ")");
      continue;
    }
    track.busy_until = end;
    track.busy_line = step.line;

    switch (step.action) {
      case Action::kMove: {
        GripperSegment seg;
        seg.start = start;
        seg.end = end;
        seg.p0 = track.p;
        seg.q0 = track.q;
        seg.p1 = step.position ? *step.position : (step.offset ? track.p + *step.offset : track.p);
        seg.q1 = step.orientation ? *step.orientation : track.q;
        track.p = seg.p1;
        track.q = seg.q1;
        s.objects_[gi].segments.push_back(seg);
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
        s.events_.push_back({start, closing ? PlanEventKind::kClose : PlanEventKind::kOpen, gi, order++});
        break;
      }
      case Action::kWait:
        break;
    }
  }

  for (std::size_t i = 0; i < sc.objects.size(); ++i) {
    const ScenarioObject& o = sc.objects[i];
    if (!o.appear_given || o.appear_at <= 0) continue;
    if (o.appear_at > s.end_time_ + kTimeEpsilon) {
      check.error(o.appear_line, "'" + o.id + "' appears at t = " + sg::number_text(o.appear_at) +
                                     " s, after the scenario's end (t = " + sg::number_text(s.end_time_) +
                                     " s); expected appear_at <= the end of the last step");
      continue;
    }
    s.events_.push_back({o.appear_at, PlanEventKind::kAppear, i, 0});
  }

  if (std::isfinite(sc.rate_hz) && sc.rate_hz > 0) {
    const double frames = s.end_time_ * sc.rate_hz;
    if (!(frames < kMaxFrames)) {
      check.error(last_step_line, "the scenario lasts " + sg::number_text(s.end_time_) + " s: at " + sg::number_text(sc.rate_hz) +
                                      " Hz that is " + sg::number_text(frames) + " frames; expected fewer than " +
                                      sg::number_text(kMaxFrames));
    } else {
      s.frame_count_ = static_cast<std::uint64_t>(std::floor(frames + 1e-6)) + 1;
    }
  }
  if (check.failed()) return Error{check.message()};

  // Appearances before actions at the same time (a close at t = appear_at
  // can grasp the newcomer); otherwise file order.
  std::stable_sort(s.events_.begin(), s.events_.end(), [](const PlanEvent& a, const PlanEvent& b) {
    if (a.t != b.t) return a.t < b.t;
    if ((a.kind == PlanEventKind::kAppear) != (b.kind == PlanEventKind::kAppear)) return a.kind == PlanEventKind::kAppear;
    return a.order < b.order;
  });
  return s;
}


void Plan::tool_pose(std::size_t object, double t, Eigen::Vector3d& p, Eigen::Quaterniond& q) const {
  const std::vector<GripperSegment>& segments = objects_[object].segments;
  const auto after = std::upper_bound(segments.begin(), segments.end(), t,
                                      [](double time, const GripperSegment& s) { return time < s.start; });
  if (after == segments.begin()) {
    p = scenario_.objects[object].position;
    q = scenario_.objects[object].orientation;
    return;
  }
  const GripperSegment& s = *(after - 1);
  if (t >= s.end || s.end <= s.start) {
    p = s.p1;
    q = s.q1;
    return;
  }
  const double f = (t - s.start) / (s.end - s.start);
  p = s.p0 + f * (s.p1 - s.p0);
  q = s.q0.slerp(f, s.q1).normalized();
}

MeasurementNoise::MeasurementNoise(double sigma_pos, double sigma_rot, std::uint64_t seed)
    : sigma_pos_(sigma_pos), sigma_rot_(sigma_rot), rng_(seed), faults_(seed ^ 0x9e3779b97f4a7c15ULL) {}

MeasurementNoise::MeasurementNoise(const Scenario& sc) : MeasurementNoise(sc.noise_pos, sc.noise_rot, sc.seed) {
  outlier_chance_ = sc.rate_hz > 0 ? std::min(1.0, sc.outliers_per_s / sc.rate_hz) : 0.0;
  outlier_m_ = sc.outlier_m;
  dropout_ = sc.dropout;
}

bool MeasurementNoise::apply(Eigen::Vector3d& p, Eigen::Quaterniond& q) {
  if (dropout_ > 0 || outlier_chance_ > 0) {
    // Two draws per sample, always, so that one rate does not shift the other.
    const double drop = uniform_(faults_), jump = uniform_(faults_);
    Eigen::Vector3d direction(unit_normal_(faults_), unit_normal_(faults_), unit_normal_(faults_));
    if (drop < dropout_) return false;
    if (jump < outlier_chance_ && direction.norm() > 0) p += outlier_m_ * direction.normalized();
  }
  if (!active()) return true;
  // Always six draws per object, so that one sigma being zero does not
  // change the other's sequence.
  Eigen::Vector3d dp, rv;
  for (int i = 0; i < 3; ++i) dp[i] = unit_normal_(rng_);
  for (int i = 0; i < 3; ++i) rv[i] = unit_normal_(rng_);
  p += sigma_pos_ * dp;
  rv *= sigma_rot_;
  const double angle = rv.norm();
  if (angle > 0) q = (Eigen::Quaterniond(Eigen::AngleAxisd(angle, rv / angle)) * q).normalized();
  return true;
}

void write_log_object(io::LogObject& out, const ScenarioObject& object, const Eigen::Vector3d& p,
                      const Eigen::Quaterniond& q, std::int8_t closed) {
  Eigen::Quaterniond w_positive = q;
  if (w_positive.w() < 0) w_positive.coeffs() = -w_positive.coeffs();  // one sign for one rotation: w >= 0
  out.id = object.id;
  out.type = object.type;
  out.p = {p.x(), p.y(), p.z()};
  out.q = {w_positive.x(), w_positive.y(), w_positive.z(), w_positive.w()};
  out.closed = closed;
}

}  // namespace sg::sim
