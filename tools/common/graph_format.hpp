// Printing triplets and graphs in the formats of SPEC §6, shared by every tool
// that shows a graph (sg eval now; sg echo later). Not real-time code.
#pragma once

#include <iosfwd>
#include <span>
#include <string>

#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace sg::io {

enum class Format { kText, kJson };

// "1.010": times in text output, to the millisecond.
std::string format_time_text(double t);
// "1.01": times in JSON output, shortest form to the microsecond.
std::string format_time_json(double t);

// "(cube_1, on_top_of, cube_2)"
std::string triplet_text(const CellModel& model, const SceneState& state, const Triplet& t);
// ["cube_1","on_top_of","cube_2"]
std::string triplet_json(const CellModel& model, const SceneState& state, const Triplet& t);

// One cycle's changes. Text: "t=1.010 + (...)" / "t=1.010 - (...)" lines;
// JSON: {"t": 1.01, "cycle": 101, "added": [...], "removed": [...]}.
// `added` and `removed` must be in stable order (stable_less).
void write_changes(std::ostream& out, Format format, const CellModel& model, const SceneState& state, double t,
                   std::uint64_t cycle, std::span<const Triplet> added, std::span<const Triplet> removed);

// A whole graph. Text: "t=1.000" then one "(s, r, o)" line per triplet;
// JSON: {"t": 1.0, "triplets": [[...], ...]}.
void write_graph(std::ostream& out, Format format, const CellModel& model, const SceneState& state, double t,
                 std::span<const Triplet> graph);

}  // namespace sg::io
