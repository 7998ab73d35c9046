// on_top_of — decides the predicate on_top_of(a, b) (docs/SEMANTICS.md
// "on_top_of"): where they meet, a's surface faces down and b's up (a flat
// face, or a curved surface at its lowest / highest region, within
// face_tilt_deg of the vertical), the vertical gap between those surfaces
// where they face each other is within contact_gap_m either way (|gap|: a
// small interpenetration from pose noise still counts as contact), and the
// contact covers at least overlap_fraction (two faces: of the smaller face;
// a line on a face: of the line or the face's width along it; a point: it
// lies over the face). The geometry is the host's (support_contact), which
// also finds that a rests on b and not b on a; this plugin holds the
// thresholds. Grippers are never on top of or under anything.
#include <sg/plugin_sdk.hpp>

#include <cmath>
#include <numbers>

namespace {

using sg::sdk::Threshold;

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

class OnTopOf {
 public:
  static constexpr const char* kName = "on_top_of";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr sg_plugin_kind kKind = SG_KIND_PREDICATE;
  static constexpr sg_relation_spec kRelations[] = {{"on_top_of"}};
  static constexpr sg_param_spec kParams[] = {
      sg::sdk::upper("contact_gap_m", 0.005, 0.01, 0.0, 0.1,
                     "largest vertical gap in metres, either way, between the upper's support surface and the "
                     "lower's where they face each other"),
      sg::sdk::upper("face_tilt_deg", 10.0, 20.0, 0.0, 45.0,
                     "largest angle in degrees between a support surface's normal and the world vertical"),
      sg::sdk::lower("overlap_fraction", 0.2, 0.1, 0.0, 1.0,
                     "smallest overlap of the two support surfaces in vertical projection, as a fraction of the "
                     "smaller (faces) or of the line (a lying can or cone)"),
  };

  // NOT real-time.
  explicit OnTopOf(const sg::sdk::Create& c)
      : contact_gap_m_(c.threshold("contact_gap_m")),
        face_tilt_rad_(c.threshold("face_tilt_deg", kRadiansPerDegree)),
        overlap_fraction_(c.threshold("overlap_fraction")) {}

  // REAL-TIME (as real-time as the host's support_contact, which the ABI
  // promises is). evaluate and explain: measures |gap| against the contact
  // gap, the overlap against its fraction and each support surface's tilt
  // against the face tilt; the cases where no contact is found, in words.
  int32_t decide(const sg::sdk::Call& call, sg::sdk::Explain& why) const noexcept {
    const sg_object_view& upper = call.subject;
    const sg_object_view& lower = *call.object;
    if (upper.is_gripper != 0) return why.fail(upper.id, " is a gripper");
    if (lower.is_gripper != 0) return why.fail(lower.id, " is a gripper");
    const double max_tilt = face_tilt_rad_[call.mode];
    sg_support_contact contact{};
    const sg_contact_status found = call.host.support_contact(upper, lower, max_tilt, contact);
    if (found < 0) return found;  // the host's error status, as it gave it
    if (found == SG_CONTACT_NOT_APPLICABLE) {
      return why.fail("no support surface within ", sg::sdk::Degrees{max_tilt}, " of the vertical: ", upper.id,
                      " facing down or ", lower.id, " facing up");
    }
    if (found == SG_CONTACT_NONE) return why.fail(upper.id, " does not rest over ", lower.id);
    if (found != SG_CONTACT_FOUND) return SG_ERR_STATE;
    if (!std::isfinite(contact.gap) || !std::isfinite(contact.overlap_fraction)) return SG_ERR_STATE;
    // |gap|: a small interpenetration from pose noise still counts as contact.
    why.measure("gap", SG_UNIT_METRES, SG_PARAM_UPPER, std::fabs(contact.gap), contact_gap_m_[call.mode]);
    why.measure("overlap", SG_UNIT_FRACTION, SG_PARAM_LOWER, contact.overlap_fraction, overlap_fraction_[call.mode]);
    // Within the tilt whenever the host finds a contact (it looks for the
    // surfaces within max_tilt): the figures, for the reader.
    why.measure("bottom tilt", SG_UNIT_RADIANS, SG_PARAM_UPPER, contact.bottom_tilt, max_tilt);
    why.measure("top tilt", SG_UNIT_RADIANS, SG_PARAM_UPPER, contact.top_tilt, max_tilt);
    if (contact.gap < 0) why.note(upper.id, " reaches ", sg::sdk::Millimetres{-contact.gap}, " into ", lower.id);
    return why.verdict();
  }

  // NOT real-time. Beyond the destroy gap the surfaces cannot be in contact
  // (the objects' distance is at most the vertical gap).
  double reach(sg_relation_index /*relation*/) const noexcept { return contact_gap_m_[SG_MODE_DESTROY]; }

 private:
  Threshold contact_gap_m_;
  Threshold face_tilt_rad_;
  Threshold overlap_fraction_;
};

}  // namespace

SG_SDK_PLUGIN(OnTopOf)
