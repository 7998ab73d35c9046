// holding — decides the predicate holding(g, x) (docs/SEMANTICS.md
// "holding"): g is a closed gripper, x is not a gripper, and g's tool point
// is inside x: its signed distance to x's surface (negative inside) is at
// most surface_distance_m. Wherever x is grasped — a plank at its end, a
// lying can off its centre, a box near a corner — not only near its centre.
// The gripper's closing flag, not contact geometry, says whether it grasps;
// a tool point inside two touching parts holds both.
#include <sg/plugin_sdk.hpp>

#include <algorithm>
#include <cmath>

#include "shape_distance.hpp"

namespace {

class Holding {
 public:
  static constexpr const char* kName = "holding";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr sg_plugin_kind kKind = SG_KIND_PREDICATE;
  static constexpr sg_relation_spec kRelations[] = {{"holding"}};
  static constexpr sg_param_spec kParams[] = {
      sg::sdk::upper("surface_distance_m", 0.0, 0.01, -1.0, 1.0,
                     "largest signed distance in metres from the gripper's tool point to the held object's "
                     "surface (negative: inside it; 0: inside or on it)"),
  };

  // NOT real-time.
  explicit Holding(const sg::sdk::Create& c) : distance_m_(c.threshold("surface_distance_m")) {}

  // REAL-TIME. evaluate and explain: the tool point's signed distance to
  // the object's surface against surface_distance_m, and the flag.
  int32_t decide(const sg::sdk::Call& call, sg::sdk::Explain& why) const noexcept {
    const sg_object_view& gripper = call.subject;
    const sg_object_view& object = *call.object;
    if (gripper.is_gripper == 0) return why.fail(gripper.id, " is not a gripper");
    if (object.is_gripper != 0) return why.fail(object.id, " is a gripper");
    const double distance = sg::plugins::signed_distance(object, gripper.position);
    if (gripper.closed == 0) {
      // Open: it holds nothing, wherever its tool point is (the distance, if
      // there is one, for the reader).
      if (std::isfinite(distance)) {
        why.measure("distance", SG_UNIT_METRES, SG_PARAM_UPPER, distance, distance_m_[call.mode]);
      }
      return why.fail(gripper.id, " is open");
    }
    if (!std::isfinite(distance)) return SG_ERR_STATE;  // a shape without an inside, or a bad pose
    why.measure("distance", SG_UNIT_METRES, SG_PARAM_UPPER, distance, distance_m_[call.mode]);
    return why.verdict();
  }

  // NOT real-time. The tool point is at most the destroy distance from the
  // object's surface (nothing when it must be inside).
  double reach(sg_relation_index /*relation*/) const noexcept {
    return std::max(0.0, distance_m_[SG_MODE_DESTROY]);
  }

 private:
  sg::sdk::Threshold distance_m_;
};

}  // namespace

SG_SDK_PLUGIN(Holding)
