#include "cli.hpp"

#include <cmath>
#include <cstdlib>
#include <system_error>

namespace sg::cli {

std::filesystem::path default_cell_config() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = (exe.parent_path() / ".." / "share" / "sg" / "config" / "thesis_cell.toml").lexically_normal();
    if (std::filesystem::exists(installed, ec)) return installed;
  }
  return std::filesystem::path(SG_SOURCE_CONFIG_DIR) / "thesis_cell.toml";
}

std::optional<double> parse_number(std::string_view text) {
  const std::string s(text);
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::vector<double>> parse_number_list(std::string_view text) {
  std::vector<double> out;
  while (true) {
    const auto comma = text.find(',');
    const auto v = parse_number(text.substr(0, comma));
    if (!v) return std::nullopt;
    out.push_back(*v);
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return out;
}

}  // namespace sg::cli
