// fake_pair — two plugins in one shared object (sg_plugin_entries, through
// the SDK's SG_SDK_PLUGINS): an attribute `raised` (the object's lowest
// point above height_mm, an integer parameter, unless the boolean enabled
// is false) and a predicate `level_with` (two objects whose
// lowest points are within tolerance_m of each other and whose surfaces
// are within reach_m), sharing the SDK's support function. A cell loads
// each by name with library = "fake_pair".
#include <sg/plugin_sdk.hpp>

#include <cmath>

namespace {

// REAL-TIME. The height of the object's lowest point.
double bottom_of(const sg_object_view& x) noexcept { return x.position[2] - sg::sdk::support(x, {0, 0, -1}); }

class Raised {
 public:
  static constexpr const char* kName = "raised";
  static constexpr const char* kVersion = "test";
  static constexpr sg_plugin_kind kKind = SG_KIND_ATTRIBUTE;
  static constexpr sg_relation_spec kRelations[] = {{"raised"}};
  static constexpr sg_param_spec kParams[] = {
      sg::sdk::integer("height_mm", 10, 0, 10000, "lowest point above this height, in whole millimetres"),
      sg::sdk::boolean("enabled", true, "false: never holds"),
  };
  explicit Raised(const sg::sdk::Create& c)
      : height_m_(static_cast<double>(c.integer("height_mm")) / 1000.0), enabled_(c.boolean("enabled")) {}
  int32_t evaluate(const sg::sdk::Call& call) const noexcept {
    return enabled_ && bottom_of(call.subject) > height_m_ ? SG_HOLDS : SG_DOES_NOT_HOLD;
  }

 private:
  double height_m_;
  bool enabled_;
};

class LevelWith {
 public:
  static constexpr const char* kName = "level_with";
  static constexpr const char* kVersion = "test";
  static constexpr sg_plugin_kind kKind = SG_KIND_PREDICATE;
  static constexpr sg_relation_spec kRelations[] = {{"level_with"}};
  static constexpr sg_param_spec kParams[] = {
      sg::sdk::number("tolerance_m", 0.002, 0.0, 1.0, "largest difference in metres of the lowest points"),
      sg::sdk::number("reach_m", 0.1, 0.0, 10.0, "largest surface distance in metres"),
  };
  explicit LevelWith(const sg::sdk::Create& c) : tolerance_m_(c.number("tolerance_m")), reach_m_(c.number("reach_m")) {}
  int32_t evaluate(const sg::sdk::Call& call) const noexcept {
    const sg_object_view& a = call.subject;
    const sg_object_view& b = *call.object;
    if (a.shape == SG_SHAPE_POINT || b.shape == SG_SHAPE_POINT) return SG_DOES_NOT_HOLD;
    if (std::fabs(bottom_of(a) - bottom_of(b)) > tolerance_m_) return SG_DOES_NOT_HOLD;
    double d = 0;
    const int32_t status = call.host.surface_distance(a, b, d);
    if (status < 0) return status;
    return d <= reach_m_ ? SG_HOLDS : SG_DOES_NOT_HOLD;
  }
  double reach(sg_relation_index /*relation*/) const noexcept { return reach_m_; }

 private:
  double tolerance_m_;
  double reach_m_;
};

}  // namespace

SG_SDK_PLUGINS(Raised, LevelWith)
