// close_to — decides the predicate close_to(a, b) (docs/SEMANTICS.md "Vocabulary"): the distance
// between the two objects' surfaces (the host's, with FCL) is at most
// distance_m. The distance is symmetric, so both directions come out alike. A
// create threshold of 0 disables the relation (the thesis's tests do): it then
// never holds, the host is never asked, and it reaches nothing.
#include <sg/plugin_sdk.hpp>

#include <cmath>

namespace {

using sg::sdk::Threshold;

class CloseTo {
 public:
  static constexpr const char* kName = "close_to";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr sg_plugin_kind kKind = SG_KIND_PREDICATE;
  static constexpr sg_relation_spec kRelations[] = {{"close_to"}};
  static constexpr sg_param_spec kParams[] = {
      sg::sdk::upper("distance_m", 0.0, 0.0, 0.0, 10.0,
                     "largest surface-to-surface distance in metres; 0 disables close_to"),
  };

  // NOT real-time.
  explicit CloseTo(const sg::sdk::Create& c)
      : distance_m_(c.threshold("distance_m")), disabled_(c.value("distance_m").create == 0.0) {}

  // REAL-TIME (as real-time as the host's surface_distance, which the ABI
  // promises is). evaluate and explain: the surface distance against
  // distance_m.
  int32_t decide(const sg::sdk::Call& call, sg::sdk::Explain& why) const noexcept {
    if (disabled_) return why.fail("close_to is disabled (distance_m create 0)");
    double distance = 0.0;
    const int32_t status = call.host.surface_distance(call.subject, *call.object, distance);
    if (status < 0) return status;
    if (!std::isfinite(distance)) return SG_ERR_STATE;
    why.measure("distance", SG_UNIT_METRES, SG_PARAM_UPPER, distance, distance_m_[call.mode]);
    return why.verdict();
  }

  // NOT real-time. A disabled relation needs no pair from the broadphase.
  double reach(sg_relation_index /*relation*/) const noexcept {
    return disabled_ ? 0.0 : distance_m_[SG_MODE_DESTROY];
  }

 private:
  Threshold distance_m_;
  // Nothing can be created under a create threshold of 0, so nothing is ever
  // there to keep: the destroy value does not matter then.
  bool disabled_;
};

}  // namespace

SG_SDK_PLUGIN(CloseTo)
