#include "sg/io/graph_format.hpp"

#include <nlohmann/json.hpp>
#include <ostream>

#include "sg/io/text.hpp"
#include "sg/io/time_text.hpp"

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

std::string format_time_text(std::int64_t t_ns) { return fixed_seconds_text(t_ns, 3); }

std::string format_time_json(std::int64_t t_ns) { return exact_seconds_text(t_ns); }

// Names from a peer may hold any bytes: text shows them escaped
// (text.hpp), JSON replaces invalid UTF-8 with U+FFFD and escapes control
// characters, so every line stays one valid line of either format.
std::string triplet_text(const NamedTriplet& t) {
  return "(" + printable(t.subject) + ", " + printable(t.relation) + ", " + printable(t.object) + ")";
}

std::string triplet_json(const NamedTriplet& t) {
  return nlohmann::json::array({t.subject, t.relation, t.object})
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

namespace {

std::string json_list(std::span<const NamedTriplet> list) {
  std::string out = "[";
  for (std::size_t i = 0; i < list.size(); ++i) out += (i ? ", " : "") + triplet_json(list[i]);
  return out + "]";
}

}  // namespace

void write_changes(std::ostream& out, Format format, std::int64_t t_ns, std::uint64_t cycle,
                   std::span<const NamedTriplet> added, std::span<const NamedTriplet> removed) {
  if (format == Format::kText) {
    const std::string when = "t=" + format_time_text(t_ns);
    for (const NamedTriplet& x : added) out << when << " + " << triplet_text(x) << '\n';
    for (const NamedTriplet& x : removed) out << when << " - " << triplet_text(x) << '\n';
  } else {
    out << "{\"t\": " << format_time_json(t_ns) << ", \"cycle\": " << cycle << ", \"added\": " << json_list(added)
        << ", \"removed\": " << json_list(removed) << "}\n";
  }
}

void write_graph(std::ostream& out, Format format, std::int64_t t_ns, std::span<const NamedTriplet> graph,
                 std::optional<std::uint64_t> cycle) {
  if (format == Format::kText) {
    out << "t=" << format_time_text(t_ns) << '\n';
    for (const NamedTriplet& x : graph) out << triplet_text(x) << '\n';
  } else {
    out << "{\"t\": " << format_time_json(t_ns);
    if (cycle) out << ", \"cycle\": " << *cycle;
    out << ", \"triplets\": " << json_list(graph) << "}\n";
  }
}

}  // namespace sg::io
