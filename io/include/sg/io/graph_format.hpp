// Printing triplets and graphs in the formats of docs/SEMANTICS.md "Commands", shared by every tool
// that shows a graph (sg eval, sg echo). Not real-time code.
#pragma once

#include <compare>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace sg::io {

enum class Format { kText, kJson };

// A triplet by names, as it is printed and sent: ("cube_1", "on_top_of", "cube_2").
struct NamedTriplet {
  std::string subject, relation, object;
  auto operator<=>(const NamedTriplet&) const = default;
};

NamedTriplet named(const CellModel& model, const SceneState& state, const Triplet& t);
std::vector<NamedTriplet> named(const CellModel& model, const SceneState& state, std::span<const Triplet> list);

// Times are integer nanoseconds (time_text.hpp), printed from the integer,
// so that an epoch time prints as exactly as one near 0.
// "1.010", "1700000000.010": times in text output, to the millisecond.
std::string format_time_text(std::int64_t t_ns);
// "1.01", "1700000000.123456789": times in JSON output, exact, the fewest
// decimals (at least one).
std::string format_time_json(std::int64_t t_ns);

// "(cube_1, on_top_of, cube_2)" and ["cube_1","on_top_of","cube_2"]
std::string triplet_text(const NamedTriplet& t);
std::string triplet_json(const NamedTriplet& t);

// One cycle's changes. Text: "t=1.010 + (...)" / "t=1.010 - (...)" lines;
// JSON: {"t": 1.01, "cycle": 101, "added": [...], "removed": [...]}.
void write_changes(std::ostream& out, Format format, std::int64_t t_ns, std::uint64_t cycle,
                   std::span<const NamedTriplet> added, std::span<const NamedTriplet> removed);

// A whole graph. Text: "t=1.000" then one "(s, r, o)" line per triplet;
// JSON: {"t": 1.0, "triplets": [...]}, with "cycle" after "t" when given.
void write_graph(std::ostream& out, Format format, std::int64_t t_ns, std::span<const NamedTriplet> graph,
                 std::optional<std::uint64_t> cycle = std::nullopt);

}  // namespace sg::io
