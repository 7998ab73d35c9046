// The command-line options every DDS tool shares (sg echo, dot, record,
// replay, status; sgd; sg-sim --publish; sg-bridge-tcp), declared once on a
// CLI11 app (sg/io/command_line.hpp), with their checks.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "sg/io/command_line.hpp"

namespace sg::tools {

// "" if `cell` can name a cell: a ROS 2 name token (it is part of the cell's
// topic names, /sg/<cell>/...) of 1 to 63 characters; else the reason.
std::string check_cell_name(std::string_view cell);

// A --dds-config FILE that exists, or the reason it is unusable ("" if fine).
std::string check_dds_config(const std::filesystem::path& file);

// --cell NAME into `cell` (checked by check_cell_name; its default is
// whatever `cell` holds).
CLI::Option* add_cell_option(CLI::App& app, std::string& cell);

// --source NAME into `source`: the name a pose source gives its frames
// (PoseArray.source; sgd counts and checks each source apart). Printable
// UTF-8, at most 63 bytes. Two sources of one cell need two names.
CLI::Option* add_source_option(CLI::App& app, std::string& source, const std::string& default_name);

// --dds-config FILE.xml into `file` (checked by check_dds_config).
CLI::Option* add_dds_config_option(CLI::App& app, std::optional<std::filesystem::path>& file);

}  // namespace sg::tools
