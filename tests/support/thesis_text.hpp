// The thesis cell's text for tests, as shipped or with its rules decided at
// once. Header-only, no engine dependency: unit, integration and acceptance
// tests share it. Not real-time code.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace sg::test {

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::filesystem::path source_config_dir() { return SG_SOURCE_CONFIG_DIR; }

// The shipped cell names its actions file relative to itself
// ([cell] actions = "thesis_actions.toml"): a copy written elsewhere names
// it by its absolute path.
inline std::string with_absolute_actions(std::string text) {
  const std::string line = "actions = \"thesis_actions.toml\"";
  if (const std::size_t at = text.find(line); at != std::string::npos) {
    text.replace(at, line.size(), "actions = \"" + (source_config_dir() / "thesis_actions.toml").string() + "\"");
  }
  return text;
}

// The shipped thesis cell's text, to be written anywhere.
inline std::string shipped_thesis_text() {
  return with_absolute_actions(read_text(source_config_dir() / "thesis_cell.toml"));
}

// Removes a top-level table ("[dwell]" with its keys, up to the next blank
// line) from a config's text.
inline std::string without_table(std::string text, const std::string& header) {
  const std::size_t at = text.find("\n" + header + "\n");
  if (at == std::string::npos) return text;
  const std::size_t end = text.find("\n\n", at + 1);
  text.erase(at + 1, end == std::string::npos ? std::string::npos : end - at);
  return text;
}

// The thesis cell's rules decided at once: the shipped cell without its
// declared noise (so no pose filter) and without its dwells. What the tests
// of the rules themselves use; the tests of noise and dwell use the cell as
// shipped.
inline std::string immediate_thesis_text() {
  return without_table(without_table(shipped_thesis_text(), "[noise]"), "[dwell]");
}

// immediate_thesis_text() in a file, for tools run with --config: written
// once per test process, in the temporary directory, removed at its exit.
inline std::filesystem::path immediate_thesis_file() {
  struct File {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("sg_thesis_immediate_" + std::to_string(::getpid()) + ".toml");
    File() { std::ofstream(path) << immediate_thesis_text(); }
    File(const File&) = delete;
    File& operator=(const File&) = delete;
    ~File() {
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
    }
  };
  static const File file;
  return file.path;
}

}  // namespace sg::test
