// Small helpers shared by the command-line tools. Not real-time code.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sg::cli {

// Exit codes of every sg command (SPEC §6).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the run itself failed
inline constexpr int kExitBadInput = 2;  // bad arguments, config or unreadable file

// The cell config used when --config is not given: the thesis cell, from the
// install (<exe>/../share/sg/config) or else from the source tree.
std::filesystem::path default_cell_config();

// Parses "a,b,c" into numbers; nullopt on any malformed or non-finite entry.
std::optional<std::vector<double>> parse_number_list(std::string_view text);

// A finite number, or nullopt.
std::optional<double> parse_number(std::string_view text);

}  // namespace sg::cli
