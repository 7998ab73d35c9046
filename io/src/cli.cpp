#include "sg/io/cli.hpp"

#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <system_error>

namespace sg::cli {

int guarded_main(const char* tool, int (*body)(int, char**), int argc, char** argv) noexcept {
  try {
    return body(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << tool << ": stopped by an unexpected error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << tool << ": stopped by an unexpected error of unknown kind\n";
  }
  return kExitFailure;
}

std::filesystem::path default_cell_config_for(const std::filesystem::path& exe) {
  const std::filesystem::path bin = exe.parent_path();
  auto installed = (bin / ".." / "share" / "sg" / "thesis_cell.toml").lexically_normal();
  std::error_code ec;
  if (std::filesystem::exists(installed, ec)) return installed;
  if (std::filesystem::equivalent(bin, SG_BUILD_BIN_DIR, ec) && !ec) {
    return std::filesystem::path(SG_SOURCE_CONFIG_DIR) / "thesis_cell.toml";
  }
  return installed;
}

std::filesystem::path default_cell_config() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  // Without /proc there is no telling where the executable lives: the source
  // tree is the only guess left (and the load error names it).
  if (ec) return std::filesystem::path(SG_SOURCE_CONFIG_DIR) / "thesis_cell.toml";
  return default_cell_config_for(exe);
}

std::optional<double> parse_number(std::string_view text) {
  const std::string s(text);
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

namespace {

// "a,b,c": every entry through parse_one, or nullopt if one fails.
template <typename T, typename Parse>
std::optional<std::vector<T>> parse_list(std::string_view text, Parse parse_one) {
  std::vector<T> out;
  while (true) {
    const auto comma = text.find(',');
    const std::optional<T> v = parse_one(text.substr(0, comma));
    if (!v) return std::nullopt;
    out.push_back(*v);
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return out;
}

}  // namespace

std::optional<std::int64_t> parse_time(std::string_view text, int unit_digits) {
  const io::ParsedTime t = io::parse_time_ns(text, unit_digits);
  if (!t.ok()) return std::nullopt;
  return t.ns;
}

std::optional<std::vector<std::int64_t>> parse_time_list(std::string_view text, int unit_digits) {
  return parse_list<std::int64_t>(text, [unit_digits](std::string_view entry) { return parse_time(entry, unit_digits); });
}

}  // namespace sg::cli
