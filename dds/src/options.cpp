#include "sg/dds/options.hpp"

#include <system_error>

namespace sg::tools {

std::string check_cell_name(std::string_view cell) {
  if (cell.empty()) return "--cell needs a non-empty name";
  if (cell.size() > 63) {
    return "--cell '" + std::string(cell) + "' is " + std::to_string(cell.size()) +
           " characters long; a cell name has at most 63 (the bound of the DDS key)";
  }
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
