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
#include <string_view>
#include <utility>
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


// --- Ranges (sg-perf, sg-sim, sg-bridge-tcp, sg-latency) ---------------------

// A finite number in [lo, hi]: "must be a number in [0, 1], not '1.5'".
CLI::Validator number_in(double lo, double hi);
// A finite number in [lo, hi): "must be a number in [0, 1), not '1'".
CLI::Validator number_in_half_open(double lo, double hi);

// A whole number written in decimal digits only (no sign, point, exponent or
// base prefix: CLI11's own conversion would read 010 as octal and -1 as
// 2^64 - 1), or nullopt.
std::optional<std::uint64_t> parse_count(std::string_view text);
// Such a number in [lo, hi]: "must be a whole number in [1, 200000], not '0'".
CLI::Validator count_in(std::uint64_t lo, std::uint64_t hi);

// An option NAME N into `value`, checked by count_in(lo, hi) and read with
// parse_count(); `hi` must fit in T.
template <typename T>
CLI::Option* add_count_option(CLI::App& app, const std::string& name, T& value, std::uint64_t lo, std::uint64_t hi,
                              const std::string& help) {
  return app
      .add_option_function<std::string>(
          name, [&value](const std::string& v) { value = static_cast<T>(parse_count(v).value_or(0)); }, help)
      ->check(count_in(lo, hi))
      ->option_text("N");
}


// --- Choices (sg-perf, sg-sim, sg-bridge-tcp) ---------------------------------

// One of `names`: "must be one of newline, length, not 'lenght' (did you
// mean 'length'?)".
CLI::Validator one_of(std::vector<std::string> names);

// An option NAME a|b|... whose words map to values of `value`'s type.
template <typename T>
CLI::Option* add_choice_option(CLI::App& app, const std::string& name, T& value,
                               std::vector<std::pair<std::string, T>> choices, const std::string& help) {
  std::vector<std::string> names;
  std::string text;
  for (const auto& [word, v] : choices) {
    names.push_back(word);
    text += (text.empty() ? "" : "|") + word;
  }
  return app
      .add_option_function<std::string>(
          name,
          [&value, choices = std::move(choices)](const std::string& w) {
            for (const auto& [word, v] : choices) {
              if (word == w) value = v;
            }
          },
          help)
      ->check(one_of(std::move(names)))
      ->option_text(text);
}

}  // namespace sg::cli
