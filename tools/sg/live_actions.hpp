// A live cell's actions, as they are done: its graph stream
// (rt/sg/<cell>/scene_graph and scene_graph_events, dds/graph_subscriber.hpp)
// cut as it comes by demo::Segmenter with the cell's [segment] times, and
// its objects' types from its pose stream (rt/sg/<cell>/poses). What sg
// segment --cell and sg task follow --cell follow (docs/DEMONSTRATION.md
// "Live").
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "sg/cell_model.hpp"
#include "sg/demonstration/segment.hpp"

namespace sg::tools {

struct LiveCellOptions {
  std::string cell;
  std::optional<double> timeout;  // stop once nothing arrived for this long (s)
  std::optional<std::filesystem::path> dds_config;
};

// --cell NAME (its `cell_option`, to exclude --poses with), --timeout S
// and --dds-config FILE.
CLI::Option* add_live_cell_options(CLI::App& app, LiveCellOptions& o);

struct LiveCut {
  // Each action, once it is over; false stops the following.
  std::function<bool(const demo::Action&)> on_action;
  // The graph, each time it changed while no action is under way (may be
  // empty).
  std::function<void(const demo::Graph&)> on_quiet_graph;
  // When set, filled with every object's type as its poses come.
  std::map<std::string, std::string>* types = nullptr;
};

// Follows cell `o.cell` until stopped (SIGINT, SIGTERM), --timeout, or
// on_action returning false; an action under way when it stops is said on
// stderr and not handed out. The stream's clock is the newest pose time
// seen, and the wall clock's pace when no pose comes: an action is over once
// the graph has been quiet for the settle and flicker times of that clock.
// Exit status: 0; 1 when no graph came within --timeout or DDS failed; 2
// for a DDS config Cyclone refuses. Says what it does on stderr after `tool`.
int follow_live_cut(const std::string& tool, const LiveCellOptions& o, const CellModel& model, const LiveCut& cut);

// The cell's [segment] settle and flicker times.
demo::SegmentOptions segment_options(const CellModel& model);

}  // namespace sg::tools
