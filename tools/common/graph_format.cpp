#include "graph_format.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>

namespace sg::io {

std::string format_time_text(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", t);
  return buf;
}

std::string format_time_json(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  std::string s = buf;
  while (s.size() > 1 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s;
}

std::string triplet_text(const CellModel& model, const SceneState& state, const Triplet& t) {
  return "(" + std::string(state.object_id(t.subject)) + ", " + model.relation(t.relation).name + ", " +
         std::string(state.object_id(t.object)) + ")";
}

std::string triplet_json(const CellModel& model, const SceneState& state, const Triplet& t) {
  return nlohmann::json::array({std::string(state.object_id(t.subject)), model.relation(t.relation).name,
                                std::string(state.object_id(t.object))})
      .dump();
}

namespace {

std::string json_list(const CellModel& model, const SceneState& state, std::span<const Triplet> list) {
  std::string out = "[";
  for (std::size_t i = 0; i < list.size(); ++i) {
    out += (i ? ", " : "") + triplet_json(model, state, list[i]);
  }
  return out + "]";
}

}  // namespace

void write_changes(std::ostream& out, Format format, const CellModel& model, const SceneState& state, double t,
                   std::uint64_t cycle, std::span<const Triplet> added, std::span<const Triplet> removed) {
  if (format == Format::kText) {
    const std::string when = "t=" + format_time_text(t);
    for (const Triplet& x : added) out << when << " + " << triplet_text(model, state, x) << '\n';
    for (const Triplet& x : removed) out << when << " - " << triplet_text(model, state, x) << '\n';
  } else {
    out << "{\"t\": " << format_time_json(t) << ", \"cycle\": " << cycle
        << ", \"added\": " << json_list(model, state, added) << ", \"removed\": " << json_list(model, state, removed)
        << "}\n";
  }
}

void write_graph(std::ostream& out, Format format, const CellModel& model, const SceneState& state, double t,
                 std::span<const Triplet> graph) {
  if (format == Format::kText) {
    out << "t=" << format_time_text(t) << '\n';
    for (const Triplet& x : graph) out << triplet_text(model, state, x) << '\n';
  } else {
    out << "{\"t\": " << format_time_json(t) << ", \"triplets\": " << json_list(model, state, graph) << "}\n";
  }
}

}  // namespace sg::io
