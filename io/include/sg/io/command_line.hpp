// The one way an sg executable reads its command line: CLI11 (Debian's
// libcli11-dev), set up so that every tool behaves alike (docs/SEMANTICS.md
// "Commands"):
//   - `--help` (and `-h`) prints the generated help on stdout, exit 0;
//   - a bad argument prints one line on stderr that names the tool and the
//     argument — "sg eval: --period-ms: must be a finite number > 0" — and a
//     pointer to --help, exit 2 (cli::kExitBadInput);
//   - an unknown option gets the nearest known one ("did you mean
//     '--timeout'?"), an option without its value "--timeout needs a value".
// Not real-time code.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/graph_format.hpp"

namespace sg::cli {

// A tool's command line. Declare options on app() (CLI11's own calls, and the
// helpers below), then parse(); after it, check what CLI11 cannot say (one
// option only with another, a file that must open) and report those with
// usage_error(), so that they read like CLI11's.
class CommandLine {
 public:
  // `tool` as the user types it ("sg eval", "sgd"); `description` the first
  // paragraph of --help.
  CommandLine(std::string tool, std::string description);

  [[nodiscard]] CLI::App& app() noexcept { return app_; }
  [[nodiscard]] const std::string& tool() const noexcept { return tool_; }

  // nullopt: go on and run. Otherwise the exit code to return at once: 0
  // after --help, 2 after a bad argument (already reported on stderr).
  [[nodiscard]] std::optional<int> parse(int argc, const char* const* argv);

  // "<tool>: <message>" and the pointer to --help on stderr; kExitBadInput.
  [[nodiscard]] int usage_error(const std::string& message) const;

 private:
  // The first argument of `at` that nothing declared, reported.
  [[nodiscard]] std::optional<int> report_extras(const CLI::App& at) const;
  // The first undeclared argument of the subcommand parsed and its parents.
  [[nodiscard]] std::optional<int> report_all_extras() const;

  std::string tool_;
  CLI::App app_;
};

// Validators, as CLI11 takes them (option->check(...)). Each names what it
// wants; CLI11 prefixes the option's name.
const CLI::Validator& finite_number();    // a finite number
const CLI::Validator& positive_number();  // a finite number > 0
const CLI::Validator& non_negative();     // a finite number >= 0
// "a,b,c" of times as the pose log's "t" is read (parse_time_list()).
const CLI::Validator& time_list();

// --format text|json into `format`.
CLI::Option* add_format_option(CLI::App& app, io::Format& format);

// A time option given as text ("--at 1.5,2.000000001"): stored as text,
// checked by time_list(), read exactly with parse_time_list() after parse().
CLI::Option* add_time_list_option(CLI::App& app, const std::string& name, std::string& text,
                                  const std::string& help);

}  // namespace sg::cli
