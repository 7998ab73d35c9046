// sg plugin SDK: a C++ plugin is its evaluate function and a parameter list.
// Installed next to <sg/plugin.h> (sg::plugin_api); header-only, so each .so
// gets its own copy and nothing here is part of the ABI (docs/PLUGINS.md
// "The SDK").
//
// A plugin is a class P with:
//
//   static constexpr const char* kName = "close_to";   // the .so's name
//   static constexpr const char* kVersion = "1.0.0";
//   static constexpr sg_plugin_kind kKind = SG_KIND_PREDICATE;
//   static constexpr sg_relation_spec kRelations[] = {{"close_to"}};
//   static constexpr sg_param_spec kParams[] = {sg::sdk::upper(...), ...};  // optional
//
//   explicit P(const sg::sdk::Create& c);  // optional (else P()): NOT real-time;
//                                          // read c.threshold("..."), c.number("...");
//                                          // throw sg::sdk::Refusal("...") to refuse
//   int32_t evaluate(const sg::sdk::Call& call) const noexcept;  // REAL-TIME
//   double reach(sg_relation_index relation) const noexcept;     // optional (else 0)
//
// or, instead of evaluate, to explain its answers as well (sg_plugin.explain):
//
//   int32_t decide(const sg::sdk::Call& call, sg::sdk::Explain& why) const noexcept;  // REAL-TIME
//
// which measures through `why` (why.measure(...) for a value against its
// threshold, why.fail(...) for a reason that is no number) and returns
// why.verdict() or a negative status. The SDK writes evaluate as decide with
// an Explain that records nothing, and explain as decide with one that fills
// the sg_explanation: one function decides both, so they cannot drift.
//
// and one line, `SG_SDK_PLUGIN(P)`, which defines sg_plugin_entry. The SDK
// writes create, evaluate, reach, destroy, explain and the descriptor; checks the
// values against kParams before P's constructor runs (check_values); checks
// every evaluate call (instance, subject, object for predicates, relation
// index, mode) before P::evaluate sees it; and lets no C++ exception cross
// the C boundary: in create a Refusal becomes SG_ERR_PARAM, bad_alloc
// SG_ERR_NOMEM, anything else SG_ERR_STATE, each with a sentence in err; an
// exception out of an evaluate that is not noexcept becomes SG_ERR_STATE.
//
// Threads: one P serves every SceneState of a cell, from several threads at
// once (sg/plugin.h "Threads"): evaluate and reach are const and must stay
// so — no mutable members, no cache. decide too, and it must decide the
// same whether why records or not (why.explaining() only saves work for words).
#ifndef SG_PLUGIN_SDK_HPP
#define SG_PLUGIN_SDK_HPP

#include <sg/plugin.h>

#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace sg::sdk {

// ---------------------------------------------------------------- parameters

// A threshold the measured value must stay at or below (create <= destroy).
constexpr sg_param_spec upper(const char* name, double create, double destroy, double min, double max,
                              const char* help) noexcept {
  return sg_param_spec{name, SG_PARAM_UPPER, create, destroy, min, max, help};
}

// A threshold the measured value must reach (create >= destroy).
constexpr sg_param_spec lower(const char* name, double create, double destroy, double min, double max,
                              const char* help) noexcept {
  return sg_param_spec{name, SG_PARAM_LOWER, create, destroy, min, max, help};
}

// One plain number.
constexpr sg_param_spec number(const char* name, double value, double min, double max, const char* help) noexcept {
  return sg_param_spec{name, SG_PARAM_NUMBER, value, value, min, max, help};
}

// One whole number in [min, max].
constexpr sg_param_spec integer(const char* name, double value, double min, double max, const char* help) noexcept {
  return sg_param_spec{name, SG_PARAM_INTEGER, value, value, min, max, help};
}

// A switch: true or false in the config.
constexpr sg_param_spec boolean(const char* name, bool value, const char* help) noexcept {
  return sg_param_spec{name, SG_PARAM_BOOLEAN, value ? 1.0 : 0.0, value ? 1.0 : 0.0, 0.0, 1.0, help};
}

// NOT real-time. Writes one NUL-terminated sentence into err (when there is
// room); a host that passes no buffer gets the status alone.
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
inline void write_error(char* err, std::size_t err_size, const char* format, ...) noexcept {
  if (err == nullptr || err_size == 0) return;
  va_list args;
  va_start(args, format);
  (void)std::vsnprintf(err, err_size, format, args);  // a longer message is cut to err_size
  va_end(args);
}

// NOT real-time. printf-style text, for a Refusal's sentence.
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
inline std::string format(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return n < 0 ? std::string() : std::string(buf, static_cast<std::size_t>(n) < sizeof buf ? static_cast<std::size_t>(n) : sizeof buf - 1);
}

// NOT real-time. The host's config loader already checks count, range and
// create/destroy order against the specs; the plugin checks again so that a
// host that forgot (or a test calling create directly) gets SG_ERR_PARAM and a
// sentence, never a plugin running on values it cannot honour.
inline int32_t check_values(const char* plugin, const sg_param_spec* specs, uint32_t spec_count,
                            const sg_param_value* values, uint32_t value_count, char* err,
                            std::size_t err_size) noexcept {
  if (value_count != spec_count || (spec_count > 0 && values == nullptr)) {
    write_error(err, err_size, "%s: expected %u parameter values, got %u", plugin,
                static_cast<unsigned>(spec_count), static_cast<unsigned>(value_count));
    return SG_ERR_PARAM;
  }
  for (uint32_t i = 0; i < spec_count; ++i) {
    const sg_param_spec& spec = specs[i];
    const sg_param_value& value = values[i];
    if (!std::isfinite(value.create) || !std::isfinite(value.destroy)) {
      write_error(err, err_size, "%s: %s must be a finite number", plugin, spec.name);
      return SG_ERR_PARAM;
    }
    if (value.create < spec.min || value.create > spec.max || value.destroy < spec.min ||
        value.destroy > spec.max) {
      write_error(err, err_size, "%s: %s (create %g, destroy %g) must lie in [%g, %g]", plugin,
                  spec.name, value.create, value.destroy, spec.min, spec.max);
      return SG_ERR_PARAM;
    }
    const bool single = spec.kind == SG_PARAM_NUMBER || spec.kind == SG_PARAM_INTEGER || spec.kind == SG_PARAM_BOOLEAN;
    const bool ordered = (spec.kind == SG_PARAM_UPPER && value.create <= value.destroy) ||
                         (spec.kind == SG_PARAM_LOWER && value.create >= value.destroy) ||
                         (single && value.create == value.destroy);
    const bool whole = spec.kind != SG_PARAM_INTEGER || std::floor(value.create) == value.create;
    const bool switch_value = spec.kind != SG_PARAM_BOOLEAN || value.create == 0.0 || value.create == 1.0;
    if (!whole || !switch_value) {
      write_error(err, err_size, "%s: %s must be %s, not %g", plugin, spec.name,
                  whole ? "true (1) or false (0)" : "a whole number", value.create);
      return SG_ERR_PARAM;
    }
    if (!ordered) {
      write_error(err, err_size,
                  "%s: %s create value %g is looser than its destroy value %g (the create "
                  "threshold must be the strict one)",
                  plugin, spec.name, value.create, value.destroy);
      return SG_ERR_PARAM;
    }
  }
  return SG_OK;
}

// REAL-TIME. Only the two modes of sg_mode are meaningful.
constexpr bool is_mode(sg_mode mode) noexcept { return mode == SG_MODE_CREATE || mode == SG_MODE_DESTROY; }

// A threshold resolved for both modes, indexed by sg_mode.
struct Threshold {
  double by_mode[2];

  // REAL-TIME. Precondition: is_mode(mode) (the SDK checks it before evaluate).
  constexpr double operator[](sg_mode mode) const noexcept { return by_mode[mode]; }
};

// NOT real-time (create). The create/destroy pair of a parameter as a Threshold,
// each value multiplied by `scale` (e.g. degrees to radians).
constexpr Threshold to_threshold(const sg_param_value& value, double scale = 1.0) noexcept {
  return Threshold{{value.create * scale, value.destroy * scale}};
}

// REAL-TIME. True when every one of the n values is finite.
inline bool all_finite(const double* v, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// ---------------------------------------------------------------- geometry
//
// What every predicate on an object's shape computes from its view, once
// here (REAL-TIME: arithmetic only, no allocation). World coordinates,
// metres; a direction need not be normalised unless said.

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
constexpr Vec3 operator+(const Vec3& a, const Vec3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(const Vec3& a) noexcept { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double k, const Vec3& a) noexcept { return {k * a.x, k * a.y, k * a.z}; }
constexpr double dot(const Vec3& a, const Vec3& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }

// The view's position (its bounding-box centre, or a tool point).
constexpr Vec3 centre(const sg_object_view& v) noexcept { return {v.position[0], v.position[1], v.position[2]}; }

// Body axis k (0: x, 1: y, 2: z) in world coordinates: column k of the
// rotation. A cylinder's and a cone's axis is axis 2 (the cone's apex on +).
constexpr Vec3 axis(const sg_object_view& v, int k) noexcept {
  return {v.rotation[0 * 3 + k], v.rotation[1 * 3 + k], v.rotation[2 * 3 + k]};
}

// The support function of the view's shape about its centre: the largest
// dot(p - centre, u) over the shape's points p, for a UNIT world vector u —
// how far the shape reaches along u (for a cone not symmetric: the apex is a
// point, the base a disc). 0 for a tool point.
inline double support(const sg_object_view& v, const Vec3& u) noexcept {
  switch (v.shape) {
    case SG_SHAPE_BOX:
      return 0.5 * (std::fabs(dot(u, axis(v, 0))) * v.dims[0] + std::fabs(dot(u, axis(v, 1))) * v.dims[1] +
                    std::fabs(dot(u, axis(v, 2))) * v.dims[2]);
    case SG_SHAPE_SPHERE: return v.dims[0];
    case SG_SHAPE_CYLINDER: {
      const double c = dot(u, axis(v, 2));
      return v.dims[0] * std::sqrt(std::fmax(0.0, 1.0 - c * c)) + 0.5 * v.dims[1] * std::fabs(c);
    }
    case SG_SHAPE_CONE: {  // base disc at -h/2 along the axis, apex at +h/2
      const double c = dot(u, axis(v, 2));
      const double apex = 0.5 * v.dims[1] * c;
      const double base = -0.5 * v.dims[1] * c + v.dims[0] * std::sqrt(std::fmax(0.0, 1.0 - c * c));
      return std::fmax(apex, base);
    }
    default: return 0.0;
  }
}

// A point of the shape farthest along the UNIT world vector u (where the
// support function is attained; on a face or an edge facing u exactly, one
// of its points: a corner, a rim point or the face's centre, consistently).
inline Vec3 support_point(const sg_object_view& v, const Vec3& u) noexcept {
  const Vec3 c = centre(v);
  switch (v.shape) {
    case SG_SHAPE_BOX: {
      Vec3 p = c;
      for (int k = 0; k < 3; ++k) {
        const Vec3 e = axis(v, k);
        const double d = dot(u, e);
        p = p + ((d > 0 ? 0.5 : d < 0 ? -0.5 : 0.0) * v.dims[k]) * e;
      }
      return p;
    }
    case SG_SHAPE_SPHERE: return c + v.dims[0] * u;
    case SG_SHAPE_CYLINDER:
    case SG_SHAPE_CONE: {
      const Vec3 a = axis(v, 2);
      const double along = dot(u, a);
      const Vec3 radial = u - along * a;  // u's part across the axis
      const double r = std::sqrt(dot(radial, radial));
      const Vec3 rim = r > 1e-12 ? (v.dims[0] / r) * radial : Vec3{};
      const double h = 0.5 * v.dims[1];
      if (v.shape == SG_SHAPE_CYLINDER) return c + (along >= 0 ? h : -h) * a + rim;
      const Vec3 apex = c + h * a;
      const Vec3 base = c + rim - h * a;
      return dot(apex - c, u) >= dot(base - c, u) ? apex : base;
    }
    default: return c;
  }
}

// The world axis-aligned bounding box of the exact shape (not of its
// bounding box): lo and hi corners.
struct Bounds {
  Vec3 lo, hi;
};
inline Bounds world_bounds(const sg_object_view& v) noexcept {
  const Vec3 c = centre(v);
  const double ex = support(v, {1, 0, 0}), nx = support(v, {-1, 0, 0});
  const double ey = support(v, {0, 1, 0}), ny = support(v, {0, -1, 0});
  const double ez = support(v, {0, 0, 1}), nz = support(v, {0, 0, -1});
  return {{c.x - nx, c.y - ny, c.z - nz}, {c.x + ex, c.y + ey, c.z + ez}};
}

// A box's face: its outward unit normal, its centre and its four corners in
// order around the face (counter-clockwise seen from outside).
struct Face {
  Vec3 normal;
  Vec3 centre;
  Vec3 corners[4];
};
// Of a BOX view, the face whose outward normal is closest to the direction d
// (d need not be unit): d = (0, 0, -1) gives the face it rests on, (0, 0, 1)
// its top. For any other shape, a degenerate face at the centre with normal
// 0 (a flat face of a cylinder or cone is a disc: its centre is
// centre ± h/2 along axis 2, its radius dims[0]).
inline Face box_face(const sg_object_view& v, const Vec3& d) noexcept {
  Face f{};
  f.centre = centre(v);
  if (v.shape != SG_SHAPE_BOX) {
    for (Vec3& p : f.corners) p = f.centre;
    return f;
  }
  int best = 0;
  double best_dot = 0, sign = 1;
  for (int k = 0; k < 3; ++k) {
    const double t = dot(d, axis(v, k));
    if (k == 0 || std::fabs(t) > best_dot) {
      best = k;
      best_dot = std::fabs(t);
      sign = t >= 0 ? 1.0 : -1.0;
    }
  }
  const Vec3 n = sign * axis(v, best);
  const int i = (best + 1) % 3, j = (best + 2) % 3;  // (i, j, best) is right-handed
  const Vec3 a = (0.5 * v.dims[i]) * axis(v, i);
  const Vec3 b = (sign * 0.5 * v.dims[j]) * axis(v, j);  // flipped with the normal: stays counter-clockwise
  f.normal = n;
  f.centre = f.centre + (0.5 * v.dims[best]) * n;
  f.corners[0] = f.centre + a + b;
  f.corners[1] = f.centre - a + b;
  f.corners[2] = f.centre - a - b;
  f.corners[3] = f.centre + a - b;
  return f;
}

// ---------------------------------------------------------------- create

// Thrown by a plugin's constructor to refuse its parameters: create returns
// SG_ERR_PARAM with "<plugin>: <what>" in err.
struct Refusal : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a plugin's constructor is given (NOT real-time): its checked values by
// name, and the cell's relation ids.
class Create {
 public:
  Create(const sg_param_spec* specs, uint32_t count, const sg_param_value* values, const sg_create_host* host) noexcept
      : specs_(specs), count_(count), values_(values), host_(host) {}

  // The values of parameter `name`. A name the plugin did not declare is its
  // own bug: std::logic_error (create then returns SG_ERR_STATE).
  [[nodiscard]] const sg_param_value& value(std::string_view name) const {
    for (uint32_t i = 0; i < count_; ++i) {
      if (name == specs_[i].name) return values_[i];
    }
    throw std::logic_error("no parameter '" + std::string(name) + "' is declared");
  }
  [[nodiscard]] Threshold threshold(std::string_view name, double scale = 1.0) const {
    return to_threshold(value(name), scale);
  }
  [[nodiscard]] double number(std::string_view name) const { return value(name).create; }
  [[nodiscard]] std::int64_t integer(std::string_view name) const {
    return static_cast<std::int64_t>(value(name).create);
  }
  [[nodiscard]] bool boolean(std::string_view name) const { return value(name).create != 0.0; }
  [[nodiscard]] const sg_param_value* values() const noexcept { return values_; }

  [[nodiscard]] bool offers_relation_id() const noexcept { return host_ != nullptr && host_->relation_id != nullptr; }
  // The cell's id of relation `name`, or SG_NO_RELATION. Without a host that
  // offers relation_id: std::logic_error (SG_ERR_STATE).
  [[nodiscard]] sg_relation_id relation_id(const char* name) const {
    if (!offers_relation_id()) throw std::logic_error("the host offers no relation_id at create");
    return host_->relation_id(host_->ctx, name);
  }

 private:
  const sg_param_spec* specs_;
  uint32_t count_;
  const sg_param_value* values_;
  const sg_create_host* host_;
};

// ---------------------------------------------------------------- evaluate

// The host services of one evaluate call, each answering SG_ERR_STATE (or 0
// relations) when the host does not offer it. REAL-TIME.
class Host {
 public:
  explicit Host(const sg_host* host) noexcept : host_(host) {}

  [[nodiscard]] int32_t surface_distance(const sg_object_view& a, const sg_object_view& b,
                                         double& out) const noexcept {
    if (host_ == nullptr || host_->surface_distance == nullptr) return SG_ERR_STATE;
    return host_->surface_distance(host_->ctx, a.index, b.index, &out);
  }
  [[nodiscard]] sg_contact_status support_contact(const sg_object_view& upper, const sg_object_view& lower,
                                                  double max_tilt_rad, sg_support_contact& out) const noexcept {
    if (host_ == nullptr || host_->support_contact == nullptr) return SG_CONTACT_ERROR;
    return host_->support_contact(host_->ctx, upper.index, lower.index, max_tilt_rad, &out);
  }
  [[nodiscard]] bool offers_count_relations() const noexcept {
    return host_ != nullptr && host_->count_relations != nullptr;
  }
  // 0 for SG_NO_RELATION (never asked) or a host without the service.
  [[nodiscard]] uint32_t count_relations(const sg_object_view& x, sg_relation_id relation, sg_role role) const noexcept {
    if (relation == SG_NO_RELATION || !offers_count_relations()) return 0;
    return host_->count_relations(host_->ctx, x.index, relation, role);
  }

 private:
  const sg_host* host_;
};

// One evaluate call, checked: relation < relation count, a valid mode, a
// subject, and an object exactly for predicates (NULL otherwise).
struct Call {
  sg_relation_index relation;
  sg_mode mode;
  const sg_object_view& subject;
  const sg_object_view* object;
  Host host;
};


// ---------------------------------------------------------------- explain

// A number in text as degrees ("10.0°"), from radians; see Explain::fail.
struct Degrees {
  double radians;
};
// A number in text as millimetres ("5.0 mm"), from metres.
struct Millimetres {
  double metres;
};

// What decide() measures, for evaluate (records nothing: a few compares) or
// for explain (fills an sg_explanation). REAL-TIME: no allocation, no libc
// formatting; text is cut at SG_EXPLAIN_TEXT_SIZE - 1 bytes, measures past
// SG_EXPLAIN_MAX_MEASURES are tested but not recorded.
class Explain {
 public:
  // evaluate's: records nothing.
  constexpr Explain() noexcept = default;
  // explain's: fills *out (cleared here).
  explicit Explain(sg_explanation* out) noexcept : out_(out) {
    if (out_ != nullptr) *out_ = sg_explanation{};
  }

  // Whether the words will be read (explain), for work done only for them.
  [[nodiscard]] bool explaining() const noexcept { return out_ != nullptr; }

  // A measured value against its threshold, met as `kind` says (UPPER:
  // value <= threshold, LOWER: >=, NUMBER: ==; NaN is never met). Returns
  // whether it is met; an unmet measure makes the verdict SG_DOES_NOT_HOLD.
  // `name` must be a static string.
  bool measure(const char* name, sg_unit unit, sg_param_kind kind, double value, double threshold) noexcept {
    const bool met = (kind == SG_PARAM_UPPER && value <= threshold) || (kind == SG_PARAM_LOWER && value >= threshold) ||
                     (kind == SG_PARAM_NUMBER && value == threshold);
    return measure(name, unit, kind, value, threshold, met);
  }
  // The same, with the plugin's own test (a tolerance): `met` as decided.
  bool measure(const char* name, sg_unit unit, sg_param_kind kind, double value, double threshold, bool met) noexcept {
    failed_ = failed_ || !met;
    if (out_ != nullptr && out_->measure_count < SG_EXPLAIN_MAX_MEASURES) {
      out_->measures[out_->measure_count++] = sg_measure{name, unit, kind, value, threshold, met ? 1 : 0};
    }
    return met;
  }

  // Words that explain without deciding ("gripper_1 is closed"): appended
  // to the text, "; " between notes. Parts: const char* (NULL reads "?"),
  // std::string_view, integers, double (one decimal), Degrees, Millimetres.
  template <class... Parts>
  void note(const Parts&... parts) noexcept {
    if (out_ == nullptr) return;
    if (text_length_ > 0) append("; ");
    (part(parts), ...);
  }
  // A reason that is no number ("cube_1 is a gripper"): noted, and the
  // verdict is SG_DOES_NOT_HOLD. Returns SG_DOES_NOT_HOLD, for `return
  // why.fail(...)`.
  template <class... Parts>
  int32_t fail(const Parts&... parts) noexcept {
    failed_ = true;
    note(parts...);
    return SG_DOES_NOT_HOLD;
  }

  // SG_HOLDS when every measure was met and nothing failed.
  [[nodiscard]] int32_t verdict() const noexcept { return failed_ ? SG_DOES_NOT_HOLD : SG_HOLDS; }

 private:
  template <class T>
  void part(const T& v) noexcept {
    if constexpr (std::is_convertible_v<const T&, const char*>) {
      append(static_cast<const char*>(v));
    } else if constexpr (std::is_convertible_v<const T&, std::string_view>) {
      append_view(std::string_view(v));
    } else if constexpr (std::is_same_v<T, Degrees>) {
      append_fixed1(v.radians * (180.0 / 3.14159265358979323846));
      append("\u00b0");
    } else if constexpr (std::is_same_v<T, Millimetres>) {
      append_fixed1(v.metres * 1000.0);
      append(" mm");
    } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
      const auto magnitude = static_cast<unsigned long long>(v < 0 ? -(v + 1) : v) + (v < 0 ? 1ull : 0ull);
      append_integer(v < 0, magnitude);
    } else if constexpr (std::is_integral_v<T>) {
      append_integer(false, static_cast<unsigned long long>(v));
    } else {
      static_assert(std::is_floating_point_v<T>, "Explain: a part is text, a number, Degrees or Millimetres");
      append_fixed1(static_cast<double>(v));
    }
  }
  void append(const char* s) noexcept { append_view(s != nullptr ? std::string_view(s) : std::string_view("?")); }
  void append_view(std::string_view s) noexcept {
    std::size_t i = 0;
    for (; i < s.size() && text_length_ + 1 < SG_EXPLAIN_TEXT_SIZE; ++i) out_->text[text_length_++] = s[i];
    if (i < s.size()) drop_cut_character();
    out_->text[text_length_] = '\0';
  }
  // Cut short: a UTF-8 character ("°") the cut went through goes whole.
  void drop_cut_character() noexcept {
    std::size_t start = text_length_;
    while (start > 0 && (static_cast<unsigned char>(out_->text[start - 1]) & 0xC0u) == 0x80u) --start;
    if (start > 0 && static_cast<unsigned char>(out_->text[start - 1]) >= 0xC0u) {
      const auto lead = static_cast<unsigned char>(out_->text[start - 1]);
      const std::size_t length = lead >= 0xF0u ? 4 : lead >= 0xE0u ? 3 : 2;
      if (text_length_ - (start - 1) < length) text_length_ = start - 1;
    }
  }
  void append_integer(bool negative, unsigned long long v) noexcept {
    char digits[24];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && n < 24);
    if (negative) append("-");
    char forward[25];
    for (int i = 0; i < n; ++i) forward[i] = digits[n - 1 - i];
    forward[n] = '\0';
    append(forward);
  }
  // One decimal, rounded half away from zero; "nan"; "huge" (or "-huge") for
  // an infinity or a magnitude of 1e15 and more.
  void append_fixed1(double v) noexcept {
    if (std::isnan(v)) {
      append("nan");
    } else if (std::isinf(v) || std::fabs(v) >= 1e15) {
      append(v < 0 ? "-huge" : "huge");
    } else {
      append_rounded(v);
    }
  }
  void append_rounded(double v) noexcept {
    const auto tenths = static_cast<unsigned long long>(std::llround(std::fabs(v) * 10.0));
    append_integer(v < 0 && tenths != 0, tenths / 10);
    append(".");
    append_integer(false, tenths % 10);
  }

  sg_explanation* out_ = nullptr;
  bool failed_ = false;
  std::size_t text_length_ = 0;
};

// ---------------------------------------------------------------- the glue

namespace detail {

template <class P>
constexpr uint32_t param_count() noexcept {
  if constexpr (requires { P::kParams; }) {
    return static_cast<uint32_t>(std::extent_v<decltype(P::kParams)>);
  } else {
    return 0;
  }
}

template <class P>
constexpr const sg_param_spec* params() noexcept {
  if constexpr (requires { P::kParams; }) {
    return P::kParams;
  } else {
    return nullptr;
  }
}

template <class P>
constexpr uint32_t relation_count() noexcept {
  return static_cast<uint32_t>(std::extent_v<decltype(P::kRelations)>);
}

// P decides through decide(call, why) (and so explains), or through evaluate(call).
template <class P>
constexpr bool decides = requires(const P& p, const Call& c, Explain& e) { p.decide(c, e); };
template <class P>
constexpr bool evaluates = requires(const P& p, const Call& c) { p.evaluate(c); };

template <class P>
P* make(const Create& c) {
  if constexpr (std::is_constructible_v<P, const Create&>) {
    return new P(c);
  } else {
    return new P();
  }
}

// NOT real-time. No exception leaves it.
template <class P>
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_create_host* host, void** instance,
               char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  const int32_t checked = check_values(P::kName, params<P>(), param_count<P>(), values, value_count, err, err_size);
  if (checked != SG_OK) return checked;
  try {
    *instance = make<P>(Create(params<P>(), param_count<P>(), values, host));
    return SG_OK;
  } catch (const Refusal& e) {
    write_error(err, err_size, "%s: %s", P::kName, e.what());
    return SG_ERR_PARAM;
  } catch (const std::bad_alloc&) {
    write_error(err, err_size, "%s: out of memory", P::kName);
    return SG_ERR_NOMEM;
  } catch (const std::exception& e) {
    write_error(err, err_size, "%s: %s", P::kName, e.what());
    return SG_ERR_STATE;
  } catch (...) {
    write_error(err, err_size, "%s: create failed (an exception that is no std::exception)", P::kName);
    return SG_ERR_STATE;
  }
}

// REAL-TIME. The checks of every evaluate and explain call.
template <class P>
bool valid_call(const void* instance, sg_relation_index relation, sg_mode mode, const sg_object_view* subject,
                const sg_object_view* object) noexcept {
  const bool pair = P::kKind == SG_KIND_PREDICATE;
  return instance != nullptr && subject != nullptr && (object != nullptr) == pair && relation < relation_count<P>() &&
         is_mode(mode);
}

// REAL-TIME. P's decide (with `why`) or evaluate, no exception out (a
// try block costs nothing until something is thrown).
template <class P>
int32_t decide(const P& self, const Call& call, Explain& why) noexcept {
  try {
    if constexpr (decides<P>) {
      return self.decide(call, why);
    } else {
      return self.evaluate(call);
    }
  } catch (...) {
    return SG_ERR_STATE;
  }
}

// REAL-TIME.
template <class P>
int32_t evaluate(const void* instance, sg_relation_index relation, sg_mode mode, const sg_object_view* subject,
                 const sg_object_view* object, const sg_host* host) noexcept {
  if (!valid_call<P>(instance, relation, mode, subject, object)) return SG_ERR_STATE;
  const Call call{relation, mode, *subject, object, Host(host)};
  Explain nothing;
  return decide(*static_cast<const P*>(instance), call, nothing);
}

// REAL-TIME. Only for a P that decides.
template <class P>
int32_t explain(const void* instance, sg_relation_index relation, sg_mode mode, const sg_object_view* subject,
                const sg_object_view* object, const sg_host* host, sg_explanation* out) noexcept {
  if (out == nullptr || !valid_call<P>(instance, relation, mode, subject, object)) return SG_ERR_STATE;
  const Call call{relation, mode, *subject, object, Host(host)};
  Explain why(out);
  return decide(*static_cast<const P*>(instance), call, why);
}

// NOT real-time.
template <class P>
double reach(const void* instance, sg_relation_index relation) noexcept {
  if (instance == nullptr || relation >= relation_count<P>()) return 0.0;
  try {
    return static_cast<const P*>(instance)->reach(relation);
  } catch (...) {
    return std::nan("");  // the host refuses a reach that is not a finite distance >= 0
  }
}

// NOT real-time.
template <class P>
void destroy(void* instance) noexcept {
  delete static_cast<P*>(instance);
}

template <class P>
constexpr auto reach_function() noexcept {
  if constexpr (requires(const P& p, sg_relation_index r) { p.reach(r); }) {
    return &reach<P>;
  } else {
    return static_cast<double (*)(const void*, sg_relation_index)>(nullptr);
  }
}

template <class P>
constexpr auto explain_function() noexcept {
  static_assert(decides<P> != evaluates<P>,
                "a plugin class has evaluate(const Call&) or decide(const Call&, Explain&), exactly one");
  if constexpr (decides<P>) {
    return &explain<P>;
  } else {
    return static_cast<int32_t (*)(const void*, sg_relation_index, sg_mode, const sg_object_view*,
                                   const sg_object_view*, const sg_host*, sg_explanation*)>(nullptr);
  }
}

}  // namespace detail

// The descriptor of plugin class P (see the top of this file).
template <class P>
inline constexpr sg_plugin descriptor = {
    SG_PLUGIN_ABI_VERSION,
    sizeof(sg_plugin),
    P::kName,
    P::kVersion,
    P::kKind,
    detail::relation_count<P>(),
    P::kRelations,
    detail::param_count<P>(),
    detail::params<P>(),
    &detail::create<P>,
    &detail::evaluate<P>,
    detail::reach_function<P>(),
    &detail::destroy<P>,
    detail::explain_function<P>(),
};

// The descriptors of several plugin classes, for SG_SDK_PLUGINS.
template <class... P>
struct Descriptors {
  static_assert(sizeof...(P) >= 1 && sizeof...(P) <= SG_PLUGIN_MAX_ENTRIES, "1 to SG_PLUGIN_MAX_ENTRIES plugins");
  static constexpr const sg_plugin* list[] = {&descriptor<P>...};
  static constexpr std::uint32_t count = sizeof...(P);
};

}  // namespace sg::sdk

// Defines the plugin's one exported symbol for plugin class P.
#define SG_SDK_PLUGIN(P)                                                            \
  extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept {     \
    return &::sg::sdk::descriptor<P>;                                               \
  }

// Several plugin classes in one shared object: defines its one exported
// symbol, sg_plugin_entries, for them (sg/plugin.h). A cell loads each by
// its kName with `library = "<file stem>"`. Use either this or
// SG_SDK_PLUGIN in a shared object, once.
#define SG_SDK_PLUGINS(...)                                                                         \
  extern "C" SG_PLUGIN_EXPORT const sg_plugin* const* sg_plugin_entries(uint32_t* count) noexcept { \
    using All = ::sg::sdk::Descriptors<__VA_ARGS__>;                                                \
    if (count != nullptr) *count = All::count;                                                      \
    return All::list;                                                                               \
  }

#endif  // SG_PLUGIN_SDK_HPP
