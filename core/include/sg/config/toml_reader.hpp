// The one reader layer over toml++ that sg's TOML readers share: the cell
// config (core/src/config/cell_config.cpp), the scenario
// (sources/sim/src/scenario.cpp) and the TCP bridge's map
// (sources/tcp_bridge/src/map.cpp). It reads a file, parses it, gets typed
// values, checks ranges, required and unknown keys, and words every problem
// one way:
//
//   FILE:LINE:COL: TOML syntax error: DESCRIPTION
//   FILE:LINE: FIELD: expected an integer, got a string
//   FILE:LINE: FIELD: expected a value in [0, 1] m, got 2
//   FILE:LINE: FIELD: unknown key (did you mean 'KEY'?); expected one of: A, B
//   FILE:LINE: FIELD: unknown NOUN 'V' (did you mean 'W'?); expected one of: A, B
//   FILE:LINE: FIELD: missing: HINT
//
// FIELD is the value's dotted path ("capacity.triplets", "step[2].p[1]").
// Start-up and offline code: allocates.
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "sg/expected.hpp"

namespace sg::config {

// Every problem of a file (a scenario, a map: one run lists them all), or
// only the first (the cell config, whose later checks build on earlier values).
enum class ErrorPolicy { kCollect, kStopAtFirst };

// Thrown by a kStopAtFirst reader at its first error; `message` is the line.
struct ReadError {
  std::string message;
};

// The values a number may take: [lo, hi], (lo, hi], >= lo, > lo, ...
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }

  [[nodiscard]] bool contains(double v) const;
  // "in [0, 1]", "in (0, 0.01]", ">= 0", "> 0"; bounds as integers if `whole`.
  [[nodiscard]] std::string text(bool whole = false) const;
};

// The line a node was written on (0: not known).
std::uint32_t line_of(const toml::node& n);
// "a string", "an integer", "a floating-point number", ...: for "got ..." in messages.
std::string type_name(const toml::node& n);
// "a, b, c".
std::string join(std::span<const std::string_view> words);
// `prefix` "." `key`, or `key` alone at the top level.
std::string field_of(std::string_view prefix, std::string_view key);
// `field` "[" `index` "]".
std::string index_of(std::string_view field, std::size_t index);

// A TOML file's text. Errors: "FILE: is a directory; expected WHAT (TOML)",
// "FILE: cannot open WHAT (REASON); expected a readable TOML file".
Expected<std::string> read_toml_file(const std::filesystem::path& file, std::string_view what);

class TomlReader {
 public:
  TomlReader(std::filesystem::path file, ErrorPolicy policy);

  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }

  // The document, or nullopt after a syntax error (reported).
  std::optional<toml::table> parse(std::string_view text);

  // "FILE:LINE: FIELD: what" ("FILE:LINE: what" without a field, "FILE: ..."
  // at line 0). A kStopAtFirst reader throws ReadError.
  void error(std::uint32_t line, std::string_view field, std::string_view what);
  void error(const toml::node& at, std::string_view field, std::string_view what);
  // "FILE:LINE:COL: FIELD: what": a problem inside a string value (a
  // condition), `column` counted in the string's text from 1.
  void error_in_string(const toml::node& at, std::uint32_t column, std::string_view field, std::string_view what);
  // The same, and reading stops there whatever the policy: throws ReadError.
  [[noreturn]] void fail(std::uint32_t line, std::string_view field, std::string_view what);
  [[noreturn]] void fail(const toml::node& at, std::string_view field, std::string_view what);

  [[nodiscard]] bool failed() const noexcept { return !errors_.empty(); }
  // Every error, one a line, in line order (toml++ iterates keys alphabetically).
  [[nodiscard]] std::string message() const;

  // Typed values; nullopt when the value is of another type or out of range
  // (reported). A kStopAtFirst reader never returns nullopt: it throws.
  std::optional<double> number(const toml::node& n, std::string_view field);  // finite, integer or float
  std::optional<double> number(const toml::node& n, std::string_view field, const Range& range,
                               std::string_view unit);
  std::optional<std::int64_t> integer(const toml::node& n, std::string_view field);
  std::optional<std::int64_t> integer(const toml::node& n, std::string_view field, const Range& range,
                                      std::string_view unit = {});
  std::optional<bool> boolean(const toml::node& n, std::string_view field);
  std::optional<std::string> string(const toml::node& n, std::string_view field);
  // One of `choices`: "unknown NOUN 'v' (did you mean 'w'?); expected one of: ...".
  std::optional<std::string> choice(const toml::node& n, std::string_view field, std::string_view noun,
                                    std::span<const std::string_view> choices);
  const toml::table* table(const toml::node& n, std::string_view field);
  const toml::array* array(const toml::node& n, std::string_view field);
  // An array of `size` values: "expected FORM, got 2 values".
  const toml::array* array(const toml::node& n, std::string_view field, std::size_t size, std::string_view form);
  // [[FIELD]] entries: an array of tables.
  const toml::array* tables(const toml::node& n, std::string_view field);

  // Every key of `t` is one of `known`; else "PREFIX.KEY: unknown key ...".
  void check_keys(const toml::table& t, std::string_view prefix, std::span<const std::string_view> known);
  void check_keys(const toml::table& t, std::string_view prefix, std::initializer_list<std::string_view> known) {
    check_keys(t, prefix, std::span<const std::string_view>(known.begin(), known.size()));
  }
  // t[key], or nullptr and "PREFIX.KEY: missing: HINT" at the table's line.
  const toml::node* required(const toml::table& t, std::string_view prefix, std::string_view key,
                             std::string_view hint);

 private:
  void add(std::uint32_t line, std::string message);

  std::filesystem::path file_;
  ErrorPolicy policy_;
  std::vector<std::pair<std::uint32_t, std::string>> errors_;
};

}  // namespace sg::config
