// The reader layer over toml++ (sg/config/toml_reader.hpp): one wording for
// every TOML reader's problems.

#include "sg/config/toml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "sg/number_text.hpp"
#include "sg/suggest.hpp"

namespace sg::config {

bool Range::contains(double v) const {
  const bool above_lo = lo_open ? v > lo : v >= lo;
  const bool below_hi = hi_open ? v < hi : v <= hi;
  return above_lo && below_hi;
}

std::string Range::text(bool whole) const {
  auto bound = [whole](double v) {
    return whole ? std::to_string(static_cast<std::int64_t>(v)) : number_text(v);
  };
  if (std::isinf(hi)) return std::string(lo_open ? "> " : ">= ") + bound(lo);
  return std::string("in ") + (lo_open ? "(" : "[") + bound(lo) + ", " + bound(hi) + (hi_open ? ")" : "]");
}

std::uint32_t line_of(const toml::node& n) { return n.source().begin.line; }

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    default: return "a date-time";
  }
}

std::string join(std::span<const std::string_view> words) {
  std::string out;
  for (const std::string_view w : words) {
    if (!out.empty()) out += ", ";
    out += w;
  }
  return out;
}

std::string field_of(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : std::string(prefix) + "." + std::string(key);
}

std::string index_of(std::string_view field, std::size_t index) {
  return std::string(field) + "[" + std::to_string(index) + "]";
}

Expected<std::string> read_toml_file(const std::filesystem::path& file, std::string_view what) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    return Error{file.string() + ": is a directory; expected " + std::string(what) + " (TOML)"};
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    return Error{file.string() + ": cannot open " + std::string(what) + " (" +
                 std::generic_category().message(errno) + "); expected a readable TOML file"};
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return Error{file.string() + ": cannot read " + std::string(what) + " (" +
                 std::generic_category().message(errno) + ")"};
  }
  return text.str();
}

TomlReader::TomlReader(std::filesystem::path file, ErrorPolicy policy) : file_(std::move(file)), policy_(policy) {}

std::optional<toml::table> TomlReader::parse(std::string_view text) {
  try {
    return toml::parse(text, file_.string());
  } catch (const toml::parse_error& e) {
    const toml::source_position at = e.source().begin;
    add(at.line, file_.string() + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                     ": TOML syntax error: " + std::string(e.description()));
    return std::nullopt;
  }
}

void TomlReader::error(std::uint32_t line, std::string_view field, std::string_view what) {
  std::string m = file_.string();
  if (line > 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!field.empty()) m += std::string(field) + ": ";
  m += what;
  add(line, std::move(m));
}

void TomlReader::error_in_string(const toml::node& at, std::uint32_t column, std::string_view field,
                                 std::string_view what) {
  const toml::source_position pos = at.source().begin;  // the opening quote
  std::string m = file_.string() + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.column + column) + ": ";
  if (!field.empty()) m += std::string(field) + ": ";
  m += what;
  add(pos.line, std::move(m));
}

void TomlReader::add(std::uint32_t line, std::string message) {
  if (policy_ == ErrorPolicy::kStopAtFirst) throw ReadError{std::move(message)};
  errors_.emplace_back(line, std::move(message));
}

void TomlReader::error(const toml::node& at, std::string_view field, std::string_view what) {
  error(line_of(at), field, what);
}

void TomlReader::fail(std::uint32_t line, std::string_view field, std::string_view what) {
  error(line, field, what);
  throw ReadError{errors_.back().second};
}

void TomlReader::fail(const toml::node& at, std::string_view field, std::string_view what) {
  fail(line_of(at), field, what);
}

std::string TomlReader::message() const {
  std::vector<std::pair<std::uint32_t, std::string>> sorted = errors_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string out;
  for (const auto& e : sorted) {
    if (!out.empty()) out += '\n';
    out += e.second;
  }
  return out;
}

std::optional<double> TomlReader::number(const toml::node& n, std::string_view field) {
  double v = 0;
  if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    error(n, field, "expected a number, got " + type_name(n));
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    error(n, field, "expected a finite number, got " + number_text(v));
    return std::nullopt;
  }
  return v;
}

std::optional<double> TomlReader::number(const toml::node& n, std::string_view field, const Range& range,
                                         std::string_view unit) {
  const std::optional<double> v = number(n, field);
  if (v && !range.contains(*v)) {
    error(n, field, "expected a value " + range.text() + (unit.empty() ? "" : " ") + std::string(unit) +
                        ", got " + number_text(*v));
    return std::nullopt;
  }
  return v;
}

std::optional<std::int64_t> TomlReader::integer(const toml::node& n, std::string_view field) {
  if (const auto* i = n.as_integer()) return i->get();
  error(n, field, "expected an integer, got " + type_name(n));
  return std::nullopt;
}

std::optional<std::int64_t> TomlReader::integer(const toml::node& n, std::string_view field, const Range& range,
                                                std::string_view unit) {
  const std::optional<std::int64_t> v = integer(n, field);
  if (v && !range.contains(static_cast<double>(*v))) {
    error(n, field, "expected an integer " + range.text(true) + (unit.empty() ? "" : " ") + std::string(unit) +
                        ", got " + std::to_string(*v));
    return std::nullopt;
  }
  return v;
}

std::optional<bool> TomlReader::boolean(const toml::node& n, std::string_view field) {
  if (const auto* b = n.as_boolean()) return b->get();
  error(n, field, "expected true or false, got " + type_name(n));
  return std::nullopt;
}

std::optional<std::string> TomlReader::string(const toml::node& n, std::string_view field) {
  if (const auto* s = n.as_string()) return s->get();
  error(n, field, "expected a string, got " + type_name(n));
  return std::nullopt;
}

std::optional<std::string> TomlReader::choice(const toml::node& n, std::string_view field, std::string_view noun,
                                              std::span<const std::string_view> choices) {
  std::optional<std::string> v = string(n, field);
  if (v && std::find(choices.begin(), choices.end(), *v) == choices.end()) {
    error(n, field, "unknown " + std::string(noun) + " '" + *v + "'" + did_you_mean(*v, choices) +
                        "; expected one of: " + join(choices));
    return std::nullopt;
  }
  return v;
}

const toml::table* TomlReader::table(const toml::node& n, std::string_view field) {
  if (const auto* t = n.as_table()) return t;
  error(n, field, "expected a table, got " + type_name(n));
  return nullptr;
}

const toml::array* TomlReader::array(const toml::node& n, std::string_view field) {
  if (const auto* a = n.as_array()) return a;
  error(n, field, "expected an array, got " + type_name(n));
  return nullptr;
}

const toml::array* TomlReader::array(const toml::node& n, std::string_view field, std::size_t size,
                                     std::string_view form) {
  const auto* a = n.as_array();
  if (a != nullptr && a->size() == size) return a;
  error(n, field, "expected " + std::string(form) + ", got " +
                      (a != nullptr ? std::to_string(a->size()) + (a->size() == 1 ? " value" : " values")
                                    : type_name(n)));
  return nullptr;
}

const toml::array* TomlReader::tables(const toml::node& n, std::string_view field) {
  const auto* a = n.as_array();
  if (a != nullptr && a->is_array_of_tables()) return a;
  error(n, field, "expected [[" + std::string(field) + "]] tables, got " +
                      (a == nullptr ? type_name(n) : a->empty() ? "an empty array" : "an array of other values"));
  return nullptr;
}

void TomlReader::check_keys(const toml::table& t, std::string_view prefix, std::span<const std::string_view> known) {
  for (const auto& [key, value] : t) {
    if (std::find(known.begin(), known.end(), key.str()) != known.end()) continue;
    const std::uint32_t line = key.source().begin.line > 0 ? key.source().begin.line : line_of(value);
    error(line, field_of(prefix, key.str()),
          "unknown key" + did_you_mean(key.str(), known) + "; expected one of: " + join(known));
  }
}

const toml::node* TomlReader::required(const toml::table& t, std::string_view prefix, std::string_view key,
                                       std::string_view hint) {
  const toml::node* n = t.get(key);
  if (n == nullptr) error(t, field_of(prefix, key), "missing: " + std::string(hint));
  return n;
}

}  // namespace sg::config
