#include "graph_format.hpp"

#include <nlohmann/json.hpp>
#include <ostream>

#include "number_text.hpp"

namespace sg::io {

NamedTriplet named(const CellModel& model, const SceneState& state, const Triplet& t) {
  return {std::string(state.object_id(t.subject)), model.relation(t.relation).name,
          std::string(state.object_id(t.object))};
}

std::vector<NamedTriplet> named(const CellModel& model, const SceneState& state, std::span<const Triplet> list) {
  std::vector<NamedTriplet> out;
  out.reserve(list.size());
  for (const Triplet& t : list) out.push_back(named(model, state, t));
  return out;
}

std::string format_time_text(double t) { return fixed_text(t, 3); }

std::string format_time_json(double t) {
  std::string s = fixed_text(t, 6);
  while (s.size() > 1 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s;
}

std::string triplet_text(const NamedTriplet& t) { return "(" + t.subject + ", " + t.relation + ", " + t.object + ")"; }

std::string triplet_json(const NamedTriplet& t) {
  return nlohmann::json::array({t.subject, t.relation, t.object}).dump();
}

namespace {

std::string json_list(std::span<const NamedTriplet> list) {
  std::string out = "[";
  for (std::size_t i = 0; i < list.size(); ++i) out += (i ? ", " : "") + triplet_json(list[i]);
  return out + "]";
}

}  // namespace

void write_changes(std::ostream& out, Format format, double t, std::uint64_t cycle,
                   std::span<const NamedTriplet> added, std::span<const NamedTriplet> removed) {
  if (format == Format::kText) {
    const std::string when = "t=" + format_time_text(t);
    for (const NamedTriplet& x : added) out << when << " + " << triplet_text(x) << '\n';
    for (const NamedTriplet& x : removed) out << when << " - " << triplet_text(x) << '\n';
  } else {
    out << "{\"t\": " << format_time_json(t) << ", \"cycle\": " << cycle << ", \"added\": " << json_list(added)
        << ", \"removed\": " << json_list(removed) << "}\n";
  }
}

void write_graph(std::ostream& out, Format format, double t, std::span<const NamedTriplet> graph,
                 std::optional<std::uint64_t> cycle) {
  if (format == Format::kText) {
    out << "t=" << format_time_text(t) << '\n';
    for (const NamedTriplet& x : graph) out << triplet_text(x) << '\n';
  } else {
    out << "{\"t\": " << format_time_json(t);
    if (cycle) out << ", \"cycle\": " << *cycle;
    out << ", \"triplets\": " << json_list(graph) << "}\n";
  }
}

}  // namespace sg::io
