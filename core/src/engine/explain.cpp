// The host side of sg_plugin.explain (sg/explain.hpp). NOT real-time: tools
// call it; the plugin's explain it calls is real-time like evaluate.

#include "sg/explain.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>

#include "sg/cell_model.hpp"
#include "sg/pose.hpp"

namespace sg {
namespace {

// v in fixed notation with `decimals` digits, trailing zeros (and a bare
// point) dropped; "-0" is "0". Not finite: nan, inf, -inf.
std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char buf[400];  // any double's fixed form with a few decimals
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (ec != std::errc()) return "?";
  std::string s(buf, end);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

struct Shown {
  double scale;
  const char* suffix;
};

Shown shown(sg_unit unit) noexcept {
  switch (unit) {
    case SG_UNIT_METRES: return {1000.0, " mm"};
    case SG_UNIT_RADIANS: return {180.0 / std::numbers::pi, "\u00b0"};
    case SG_UNIT_FRACTION: return {100.0, " %"};
    default: return {1.0, ""};
  }
}

const char* relation_sign(sg_param_kind kind, bool met) noexcept {
  switch (kind) {
    case SG_PARAM_UPPER: return met ? "\u2264" : ">";
    case SG_PARAM_LOWER: return met ? "\u2265" : "<";
    default: return met ? "=" : "\u2260";
  }
}

// The explanation keeps to its rules (sg/plugin.h sg_explanation).
bool well_formed(const sg_explanation& e) noexcept {
  if (e.measure_count > SG_EXPLAIN_MAX_MEASURES) return false;
  for (std::uint32_t i = 0; i < e.measure_count; ++i) {
    if (e.measures[i].name == nullptr) return false;
  }
  return std::memchr(e.text, '\0', sizeof e.text) != nullptr;
}

}  // namespace

std::string to_text(const sg_measure& m, sg_mode mode) {
  std::string value;
  std::string threshold;
  if (m.unit == SG_UNIT_COUNT) {
    value = fixed(std::round(m.value), 0);
    threshold = fixed(std::round(m.threshold), 0);
  } else {
    const Shown s = shown(m.unit);
    const double v = m.value * s.scale;
    const double t = m.threshold * s.scale;
    // One decimal, more (up to four) while the two read alike but differ.
    int decimals = 1;
    value = fixed(v, decimals);
    threshold = fixed(t, decimals);
    while (decimals < 4 && value == threshold && v != t) {
      ++decimals;
      value = fixed(v, decimals);
      threshold = fixed(t, decimals);
    }
    value += s.suffix;
    threshold += s.suffix;
  }
  const char* name = m.name != nullptr ? m.name : "?";
  std::string out = std::string(name, utf8_prefix(name)) + " " + value + " " +
                    relation_sign(m.kind, m.met != 0) + " " + threshold;
  if (m.unit != SG_UNIT_COUNT) out += mode == SG_MODE_DESTROY ? " (destroy)" : " (create)";
  return out;
}

std::string to_text(const sg_explanation& e, sg_mode mode) {
  std::string out;
  const std::uint32_t n = e.measure_count < SG_EXPLAIN_MAX_MEASURES ? e.measure_count : SG_EXPLAIN_MAX_MEASURES;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!out.empty()) out += "; ";
    out += to_text(e.measures[i], mode);
  }
  // A plugin's text may be anything; what tools print and put into JSON
  // must be text.
  const std::size_t text_length = utf8_prefix(std::string_view(e.text, strnlen(e.text, sizeof e.text)));
  if (text_length > 0) {
    if (!out.empty()) out += "; ";
    out.append(e.text, text_length);
  }
  return out;
}

bool explains(const CellModel& model, RelationId relation) noexcept {
  if (!relation.valid() || relation.value() >= model.relations().size()) return false;
  return model.plugins()[model.relation(relation).plugin].descriptor().explain != nullptr;
}

bool measure(const SceneState& state, RelationId relation, ObjectIndex subject, std::optional<ObjectIndex> object,
             Measured& e) noexcept {
  const CellModel& model = state.model();
  if (!explains(model, relation)) return false;
  const auto live = [&](ObjectIndex i) { return i.valid() && i.value() < state.slot_count() && state.live(i); };
  if (!live(subject)) return false;
  const Relation& rel = model.relation(relation);
  const bool pair = rel.kind == SG_KIND_PREDICATE;
  if (pair && (!object || !live(*object) || *object == subject)) return false;
  if (!pair && object && *object != subject) return false;

  e.relation = relation;
  e.subject = subject;
  e.object = pair ? *object : subject;
  e.present = state.triplets().contains(e.subject, relation, e.object);
  // The threshold that decides the next change (hysteresis); derived
  // attributes as the engine asks them (step.cpp derive()).
  e.mode = rel.kind != SG_KIND_DERIVED && e.present ? SG_MODE_DESTROY : SG_MODE_CREATE;
  e.raw = sg_explanation{};
  // What step() passes to evaluate: the slots' views and the state's host.
  const LoadedPlugin& plugin = model.plugins()[rel.plugin];
  const int32_t v = plugin.descriptor().explain(plugin.instance(), rel.plugin_relation, e.mode,
                                                &state.object(e.subject).view,
                                                pair ? &state.object(e.object).view : nullptr, &state.host(), &e.raw);
  if ((v != SG_HOLDS && v != SG_DOES_NOT_HOLD) || !well_formed(e.raw)) return false;
  e.holds = v == SG_HOLDS;
  return true;
}

std::optional<Explanation> explain(const SceneState& state, RelationId relation, ObjectIndex subject,
                                   std::optional<ObjectIndex> object) {
  Explanation e;
  if (!measure(state, relation, subject, object, e)) return std::nullopt;
  e.text = to_text(e.raw, e.mode);
  return e;
}

std::optional<Explanation> explain(const SceneState& state, std::string_view relation, std::string_view subject,
                                   std::optional<std::string_view> object) {
  const std::optional<RelationId> r = state.model().find_relation(relation);
  const std::optional<ObjectIndex> s = state.find_object(subject);
  if (!r || !s) return std::nullopt;
  std::optional<ObjectIndex> o;
  if (object) {
    o = state.find_object(*object);
    if (!o) return std::nullopt;
  }
  return explain(state, *r, *s, o);
}

std::string to_sentence(const SceneState& state, const Explanation& e) {
  std::string out = state.model().relation(e.relation).name + "(" + std::string(state.object_id(e.subject));
  if (e.object != e.subject) out += ", " + std::string(state.object_id(e.object));
  out += e.holds ? ") holds" : ") does not hold";
  if (!e.text.empty()) out += ": " + e.text;
  return out;
}

}  // namespace sg
