#include "sg/dds/options.hpp"

#include <algorithm>
#include <cctype>
#include <system_error>

#include "sg/io/text.hpp"
#include "sg/pose.hpp"

namespace sg::tools {

// The cell is one token of its topics' ROS 2 names (/sg/<cell>/poses), so it
// follows ROS 2's rules for a name token: letters, digits and '_', not
// starting with a digit; and no "__", which ROS 2 reserves. At most 63
// characters, the bound of the names in sg's messages.
std::string check_cell_name(std::string_view cell) {
  if (cell.empty()) return "--cell needs a non-empty name";
  const std::string quoted = "--cell '" + io::printable(cell) + "'";
  if (cell.size() > 63) {
    return quoted + " is " + std::to_string(cell.size()) + " characters long; a cell name has at most 63";
  }
  const auto bad = std::find_if(cell.begin(), cell.end(), [](char c) {
    return !(std::isalnum(static_cast<unsigned char>(c)) != 0 && static_cast<unsigned char>(c) < 0x80) && c != '_';
  });
  const std::string rule =
      " (a cell name is part of its ROS 2 topic names, /sg/<cell>/...: letters, digits and '_', not starting with a "
      "digit, no '__')";
  if (bad != cell.end()) {
    return quoted + " holds '" + io::printable(std::string_view(&*bad, 1)) + "'" + rule;
  }
  if (std::isdigit(static_cast<unsigned char>(cell.front())) != 0) return quoted + " starts with a digit" + rule;
  if (cell.find("__") != std::string_view::npos) return quoted + " holds '__'" + rule;
  return "";
}

std::string check_dds_config(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return "--dds-config " + file.string() + ": no such file";
  if (!std::filesystem::is_regular_file(file, ec)) return "--dds-config " + file.string() + ": not a regular file";
  return "";
}

CLI::Option* add_cell_option(CLI::App& app, std::string& cell) {
  static const CLI::Validator kCellName(
      [](const std::string& v) {
        std::string why = check_cell_name(v);
        // CLI11 puts the option's name in front: drop ours.
        if (why.rfind("--cell ", 0) == 0) why.erase(0, 7);
        return why;
      },
      "NAME");
  return app.add_option("--cell", cell, "the cell (default: " + cell + ")")
      ->check(kCellName)
      ->option_text("NAME");
}

CLI::Option* add_source_option(CLI::App& app, std::string& source, const std::string& default_name) {
  static const CLI::Validator kSourceName(
      [](const std::string& v) -> std::string {
        if (v.size() > 63 || !printable_utf8(v)) return "'" + io::printable(v) + "' is not printable UTF-8 of at most 63 bytes";
        return "";
      },
      "NAME");
  return app.add_option("--source", source, "the source's name in every frame (default: " + default_name + ")")
      ->check(kSourceName)
      ->option_text("NAME");
}

CLI::Option* add_dds_config_option(CLI::App& app, std::optional<std::filesystem::path>& file) {
  static const CLI::Validator kDdsConfig(
      [](const std::string& v) {
        std::string why = check_dds_config(v);
        if (why.rfind("--dds-config ", 0) == 0) why.erase(0, 13);
        return why;
      },
      "FILE.xml");
  return app
      .add_option_function<std::string>(
          "--dds-config", [&file](const std::string& v) { file = v; },
          "a Cyclone DDS config (default: CYCLONEDDS_URI or Cyclone's own)")
      ->check(kDdsConfig)
      ->option_text("FILE.xml");
}

}  // namespace sg::tools
