// A demonstration's pose log run through the engine (log_run.hpp) and cut
// into actions (sg/demonstration/segment.hpp): what sg segment prints and sg
// learn learns from.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "sg/cell_model.hpp"
#include "sg/demonstration/segment.hpp"

namespace sg::tools {

struct SegmentedLog {
  demo::Segmentation segmentation;
  std::map<std::string, std::string> types;  // every object of the graph: id -> type name
};

// nullopt: the log cannot be read (said on stderr after `tool`); its bad
// lines are said and skipped, as sg eval does.
std::optional<SegmentedLog> segment_log(const std::string& tool, const std::filesystem::path& poses,
                                        const CellModel& model, std::int64_t period_ns);

}  // namespace sg::tools
