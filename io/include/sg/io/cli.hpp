// Small helpers shared by the command-line tools. Not real-time code.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sg/io/time_text.hpp"

namespace sg::cli {

// Exit codes of every sg command (docs/SEMANTICS.md "Commands").
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the run itself failed
inline constexpr int kExitBadInput = 2;  // bad arguments, config or unreadable file

// Runs a tool's body. An exception that escapes it (memory exhausted, a
// filesystem error nobody foresaw) ends the tool with one line on stderr
// naming the tool and the exception, and kExitFailure, instead of
// std::terminate's abort and core dump. Every sg executable's main is this.
int guarded_main(const char* tool, int (*body)(int, char**), int argc, char** argv) noexcept;

// The cell config used when --config is not given: the thesis cell.
// An installed executable takes <exe dir>/../share/sg/thesis_cell.toml (the
// layout of cmake --install). Only an executable in the build tree's bin/
// falls back to the source tree's config/ when that file is absent; any
// other gets the installed path, so that a missing install says where the
// file was expected instead of reading a source tree that may be gone.
std::filesystem::path default_cell_config();

// The same choice for an executable at `exe` (a testable core of the above).
std::filesystem::path default_cell_config_for(const std::filesystem::path& exe);

// A finite number, or nullopt.
std::optional<double> parse_number(std::string_view text);

// Parses "a,b,c" into times, integer nanoseconds, each from its text exactly
// as the pose log's "t" is read (time_text.hpp: exponents too; more than 9
// decimals of a second rounded to the nanosecond), in seconds by default
// (unit_digits as parse_time_ns() takes it); nullopt on any malformed or
// out-of-range entry. For --at: an epoch time given to the nanosecond names
// exactly that nanosecond.
std::optional<std::vector<std::int64_t>> parse_time_list(std::string_view text, int unit_digits = io::kSecondsDigits);

// One such time, or nullopt.
std::optional<std::int64_t> parse_time(std::string_view text, int unit_digits = io::kSecondsDigits);

}  // namespace sg::cli
