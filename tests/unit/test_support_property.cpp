// on_top_of between boxes of any size, anywhere on each other, at any tilt:
// thousands of random pairs, each checked against a reference written for
// this test alone. The reference knows nothing of the engine's polygons,
// clipping or planes: it samples points on the two faces, finds by a ray in
// the other box's own frame whether the face lies over (under) each one and
// how high, refines where that changes along each edge by bisection, and
// counts a grid for the overlap. The engine is asked through its real host
// service (support_contact) and, for the decision, through the real
// on_top_of plugin in a step(): fresh (create thresholds) and after resting
// (destroy thresholds).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;
constexpr int kTypes = 40;
#ifdef SG_SANITIZED
constexpr int kPairs = 300;  // a sample under the sanitizers (cmake/sanitizers.cmake)
#else
constexpr int kPairs = 3000;
#endif

// The thresholds the cell below declares (create, destroy).
constexpr double kGap[2] = {0.005, 0.010};
constexpr double kTilt[2] = {10 * kDeg, 20 * kDeg};
constexpr double kOverlap[2] = {0.2, 0.1};

struct Box {
  Eigen::Vector3d half;
  Eigen::Vector3d centre;
  Eigen::Matrix3d R;  // body to world
};

// Reference: the height at which the vertical line through (x, y) crosses
// the box's face at body z = face_z, and whether that point lies on the face.
bool face_height(const Box& b, double face_z, double x, double y, double& z) {
  const Eigen::Vector3d p0 = b.R.transpose() * (Eigen::Vector3d(x, y, 0) - b.centre);
  const Eigen::Vector3d d = b.R.transpose() * Eigen::Vector3d::UnitZ();
  const double s = (face_z - p0.z()) / d.z();
  const Eigen::Vector3d p = p0 + s * d;
  z = s;
  return std::abs(p.x()) <= b.half.x() && std::abs(p.y()) <= b.half.y();
}

// A point of a box's face at body z = face_z, from face coordinates u, v in [-1, 1].
Eigen::Vector3d face_point(const Box& b, double face_z, double u, double v) {
  return b.centre + b.R * Eigen::Vector3d(u * b.half.x(), v * b.half.y(), face_z);
}

struct Reference {
  bool overlap = false;
  double gap = std::numeric_limits<double>::infinity();
  double fraction = 0;
};

Reference reference(const Box& upper, const Box& lower) {
  Reference r;
  const double bottom_z = -upper.half.z(), top_z = lower.half.z();
  // Clearance where a point of one face has the other face above/below it.
  auto from_upper = [&](const Eigen::Vector3d& q, double& c) {
    double z = 0;
    if (!face_height(lower, top_z, q.x(), q.y(), z)) return false;
    c = q.z() - z;
    return true;
  };
  auto from_lower = [&](const Eigen::Vector3d& q, double& c) {
    double z = 0;
    if (!face_height(upper, bottom_z, q.x(), q.y(), z)) return false;
    c = z - q.z();
    return true;
  };
  // Each face's edges walked in 200 steps; where the other face starts or
  // stops lying over it, bisected to the crossing.
  auto walk = [&](const Box& b, double face_z, auto&& clearance) {
    const double corners[5][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
    for (int e = 0; e < 4; ++e) {
      auto at = [&](double s) {
        return face_point(b, face_z, corners[e][0] + s * (corners[e + 1][0] - corners[e][0]),
                          corners[e][1] + s * (corners[e + 1][1] - corners[e][1]));
      };
      constexpr int kSteps = 200;
      double c = 0;
      bool was = clearance(at(0), c);
      if (was) r.gap = std::min(r.gap, c);
      for (int i = 1; i <= kSteps; ++i) {
        const double s1 = static_cast<double>(i) / kSteps;
        const bool is = clearance(at(s1), c);
        if (is) r.gap = std::min(r.gap, c);
        if (is != was) {
          double in = is ? s1 : s1 - 1.0 / kSteps, out = is ? s1 - 1.0 / kSteps : s1;
          for (int k = 0; k < 60; ++k) {
            const double mid = 0.5 * (in + out);
            (clearance(at(mid), c) ? in : out) = mid;
          }
          if (clearance(at(in), c)) r.gap = std::min(r.gap, c);
        }
        was = is;
      }
    }
  };
  walk(upper, bottom_z, from_upper);
  walk(lower, top_z, from_lower);
  // The overlap: a grid on the smaller face (in projection: a face's area
  // times |its normal's z|), each cell's centre under or over the other face
  // or not.
  const double upper_area = 4 * upper.half.x() * upper.half.y() * std::abs(upper.R(2, 2));
  const double lower_area = 4 * lower.half.x() * lower.half.y() * std::abs(lower.R(2, 2));
  const bool upper_smaller = upper_area <= lower_area;
  constexpr int kGrid = 160;
  int over = 0;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      double c = 0;
      const double u = -1 + (2 * i + 1.0) / kGrid, v = -1 + (2 * j + 1.0) / kGrid;
      over += (upper_smaller ? from_upper(face_point(upper, bottom_z, u, v), c)
                             : from_lower(face_point(lower, top_z, u, v), c))
                  ? 1
                  : 0;
    }
  }
  r.fraction = static_cast<double>(over) / (kGrid * kGrid);
  r.overlap = std::isfinite(r.gap);
  return r;
}

double tilt_of(const Box& b) { return std::acos(std::clamp(b.R(2, 2), -1.0, 1.0)); }

std::array<double, 4> quaternion(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.x(), q.y(), q.z(), q.w()};
}

struct Case {
  Box lower, upper;
  int lower_type = 0, upper_type = 0;
  Reference ref;
};

class SupportProperty : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937_64 rng(20261216);
    std::uniform_real_distribution<double> unit(0, 1);
    auto log_size = [&] { return 0.01 * std::pow(200.0, unit(rng)); };  // 1 cm to 2 m
    std::ostringstream toml;
    toml.precision(17);  // the types' sizes exactly as the test knows them
    toml << "[cell]\nname = \"property\"\nperiod_ms = 10.0\n\n[capacity]\nobjects = " << 2 * kPairs + 8
         << "\ntriplets = " << 4 * kPairs << "\n\n";
    for (int t = 0; t < kTypes; ++t) {
      sizes_[t] = {log_size(), log_size(), log_size()};
      // Some plates and planks: one dimension much smaller.
      if (t % 4 == 0) sizes_[t].z() = std::max(0.002, sizes_[t].z() / 20);
      toml << "[types.box_" << t << "]\nshape = \"box\"\nsize_m = [" << sizes_[t].x() << ", " << sizes_[t].y() << ", "
           << sizes_[t].z() << "]\n";
    }
    toml << "\n[[plugin]]\nname = \"on_top_of\"\ncontact_gap_m = { create = " << kGap[0] << ", destroy = " << kGap[1]
         << " }\nface_tilt_deg = { create = 10.0, destroy = 20.0 }\noverlap_fraction = { create = " << kOverlap[0]
         << ", destroy = " << kOverlap[1] << " }\n\n[tables]\npredicates = [\n";
    for (int a = 0; a < kTypes; ++a) {
      for (int b = 0; b < kTypes; ++b) toml << "  [\"box_" << a << "\", \"on_top_of\", \"box_" << b << "\"],\n";
    }
    toml << "]\n";
    text_ = toml.str();

    auto random_rotation = [&](double max_tilt) {
      // Tilts denser towards level, so that both faces are often within the
      // strict limit and often beyond the loose one.
      const double yaw = 2 * kPi * unit(rng), heading = 2 * kPi * unit(rng),
                   tilt = max_tilt * std::pow(unit(rng), 1.5);
      return Eigen::Matrix3d(Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(heading), std::sin(heading), 0)) *
                             Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    };
    for (int k = 0; k < kPairs; ++k) {
      Case c;
      c.lower_type = static_cast<int>(rng() % kTypes);
      c.upper_type = static_cast<int>(rng() % kTypes);
      c.lower = Box{sizes_[c.lower_type] / 2, Eigen::Vector3d(8.0 * (k % 60), 8.0 * (k / 60), 1.0),
                    random_rotation(25 * kDeg)};
      c.upper.half = sizes_[c.upper_type] / 2;
      c.upper.R = random_rotation(25 * kDeg);
      // Anywhere over the lower face, from full overlap to none.
      const double spread = unit(rng) < 0.5 ? 1.1 : 0.4;
      const double reach_x = spread * (c.lower.half.x() + c.upper.half.x());
      const double reach_y = spread * (c.lower.half.y() + c.upper.half.y());
      const Eigen::Vector3d offset = c.lower.R * Eigen::Vector3d(reach_x * (2 * unit(rng) - 1),
                                                                 reach_y * (2 * unit(rng) - 1), c.lower.half.z());
      c.upper.centre = c.lower.centre + Eigen::Vector3d(offset.x(), offset.y(), 0);
      c.upper.centre.z() = c.lower.centre.z() + c.lower.half.z() + c.upper.half.z() + 0.5;
      Reference first = reference(c.upper, c.lower);
      if (first.overlap) {
        // Lower it to a gap around the thresholds (never so deep that it
        // sinks past its own middle, which the test does not ask about).
        const double deepest = -0.4 * std::min(c.upper.half.z(), c.lower.half.z()) * 2;
        const double target = std::max(deepest, -0.014 + 0.03 * unit(rng));
        c.upper.centre.z() -= first.gap - target;
      }
      c.ref = reference(c.upper, c.lower);
      cases_.push_back(c);
    }
  }

  std::vector<Obj> frame(bool resting) const {
    std::vector<Obj> out;
    for (std::size_t k = 0; k < cases_.size(); ++k) {
      const Case& c = cases_[k];
      Box lower = c.lower, upper = c.upper;
      if (resting) {
        // Both level, the upper centred on the lower, flush: on_top_of is
        // created here, then the random pose is judged by the destroy side.
        lower.R = Eigen::Matrix3d::Identity();
        upper.R = Eigen::Matrix3d::Identity();
        upper.centre = lower.centre + Eigen::Vector3d(0, 0, lower.half.z() + upper.half.z());
      }
      out.push_back(Obj{"lower_" + std::to_string(k), "box_" + std::to_string(c.lower_type),
                        {lower.centre.x(), lower.centre.y(), lower.centre.z()}, quaternion(lower.R), -1});
      out.push_back(Obj{"upper_" + std::to_string(k), "box_" + std::to_string(c.upper_type),
                        {upper.centre.x(), upper.centre.y(), upper.centre.z()}, quaternion(upper.R), -1});
    }
    return out;
  }

  // The reference's decision, or nothing when the case lies within the
  // reference's own precision of a threshold.
  static std::optional<bool> expected(const Case& c, int mode) {
    if (!c.ref.overlap) return false;
    const double tilts[2] = {tilt_of(c.upper), tilt_of(c.lower)};
    for (const double t : tilts) {
      if (std::abs(t - kTilt[mode]) < 1e-6) return std::nullopt;
    }
    if (std::abs(std::abs(c.ref.gap) - kGap[mode]) < 1e-6) return std::nullopt;
    if (std::abs(c.ref.fraction - kOverlap[mode]) < 0.03) return std::nullopt;
    return tilts[0] <= kTilt[mode] && tilts[1] <= kTilt[mode] && std::abs(c.ref.gap) <= kGap[mode] &&
           c.ref.fraction >= kOverlap[mode];
  }

  std::array<Eigen::Vector3d, kTypes> sizes_;
  std::string text_;
  std::vector<Case> cases_;
};

TEST_F(SupportProperty, GapAndOverlapOfRandomBoxesAgreeWithTheReference) {
  Cell sut(text_, true);
  sut.step(frame(false));
  int compared = 0, near_thresholds = 0, tilted_out = 0;
  for (std::size_t k = 0; k < cases_.size(); ++k) {
    const Case& c = cases_[k];
    const auto upper = sut.state().find_object("upper_" + std::to_string(k));
    const auto lower = sut.state().find_object("lower_" + std::to_string(k));
    ASSERT_TRUE(upper && lower);
    const sg_host& host = sut.state().host();
    sg_support_contact contact{};
    const double limit = 30 * kDeg;  // every random tilt lies within: the faces are always found
    const sg_contact_status found = host.support_contact(host.ctx, upper->value(), lower->value(), limit, &contact);
    ASSERT_GE(found, 0);
    if (c.ref.fraction < 0.02 || !c.ref.overlap) {
      ++near_thresholds;  // a sliver the reference's sampling cannot pin down
      continue;
    }
    ASSERT_EQ(found, SG_CONTACT_FOUND) << "case " << k << ": the faces overlap by " << c.ref.fraction;
    EXPECT_NEAR(contact.gap, c.ref.gap, 1e-7) << "case " << k;
    EXPECT_NEAR(contact.overlap_fraction, c.ref.fraction, 0.02) << "case " << k;
    EXPECT_NEAR(contact.bottom_tilt, tilt_of(c.upper), 1e-9);
    EXPECT_NEAR(contact.top_tilt, tilt_of(c.lower), 1e-9);
    tilted_out += tilt_of(c.upper) > kTilt[0] || tilt_of(c.lower) > kTilt[0];
    ++compared;
  }
  std::cout << "support_contact: " << compared << " pairs compared with the reference (" << tilted_out
            << " with a face beyond the strict tilt), " << near_thresholds << " with (almost) no overlap\n";
  EXPECT_GT(compared, kPairs / 2) << near_thresholds << " cases had (almost) no overlap";
  EXPECT_GT(tilted_out, compared / 10) << "tilts beyond the limit must be among them";
}

TEST_F(SupportProperty, OnTopOfDecidesAsTheReferenceFreshAndAfterResting) {
  for (const bool rest_first : {false, true}) {
    Cell sut(text_, true);
    std::set<std::string> rested;
    if (rest_first) {
      sut.step(frame(true));
      rested = sut.graph();
      ASSERT_GT(rested.size(), cases_.size() / 2) << "most pairs rest on each other at first";
    }
    sut.step(frame(false));
    const std::set<std::string> graph = sut.graph();
    int holds = 0, not_holds = 0, skipped = 0, by_destroy = 0;
    for (std::size_t k = 0; k < cases_.size(); ++k) {
      const std::string fact = "upper_" + std::to_string(k) + " on_top_of lower_" + std::to_string(k);
      // What rested on its lower box keeps on_top_of unless the loose
      // (destroy) thresholds fail; the rest gets it only by the strict ones.
      const int mode = rested.count(fact) != 0 ? SG_MODE_DESTROY : SG_MODE_CREATE;
      const std::optional<bool> want = expected(cases_[k], mode);
      if (!want) {
        ++skipped;
        continue;
      }
      const bool got = graph.count(fact) != 0;
      EXPECT_EQ(got, *want) << (mode == SG_MODE_CREATE ? "by create" : "by destroy") << ", case " << k << ": gap "
                            << cases_[k].ref.gap << ", overlap " << cases_[k].ref.fraction << ", tilts "
                            << tilt_of(cases_[k].upper) / kDeg << " and " << tilt_of(cases_[k].lower) / kDeg << " deg";
      (*want ? holds : not_holds) += 1;
      by_destroy += mode == SG_MODE_DESTROY;
      EXPECT_EQ(graph.count("lower_" + std::to_string(k) + " on_top_of upper_" + std::to_string(k)), 0u)
          << "case " << k << ": the reversed pair";
    }
    std::cout << (rest_first ? "after resting: " : "fresh: ") << holds << " on_top_of, " << not_holds << " not, "
              << by_destroy << " by the destroy thresholds, " << skipped << " within the reference's precision of a threshold\n";
    EXPECT_GT(holds, kPairs / 20) << "rest first: " << rest_first;
    EXPECT_GT(not_holds, kPairs / 20) << "rest first: " << rest_first;
    EXPECT_LT(skipped, kPairs / 5) << "rest first: " << rest_first;
    if (rest_first) {
      EXPECT_GT(by_destroy, kPairs / 2);
    }
  }
}

}  // namespace
}  // namespace sg::test
