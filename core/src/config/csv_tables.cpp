// The thesis's CSV form of the prior-knowledge tables (thesis §2.2.2).

#include <fstream>
#include <sstream>

#include "sg/cell_config.hpp"

namespace sg {
namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string_view rest(line);
  while (true) {
    const auto comma = rest.find(',');
    out.push_back(trim(rest.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return out;
}

}  // namespace

Expected<Ok> import_csv_table(const std::filesystem::path& file, CsvTable table, CellConfig& config) {
  std::ifstream in(file);
  if (!in) return Error{file.string() + ": cannot read the table"};
  std::string line;
  std::uint32_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::vector<std::string> f = split_fields(content);
    const SourcePos pos{file.string(), line_no};
    for (const std::string& field : f) {
      if (field.empty()) return Error{pos.str() + ": empty field in '" + content + "'"};
    }
    switch (table) {
      case CsvTable::kAttributes:
        if (f.size() != 3 || f[0] != f[2]) {
          return Error{pos.str() + ": expected 'type,attribute,type' (the type repeated), got '" + content + "'"};
        }
        config.admissible_attributes.push_back({f[0], f[1], pos});
        break;
      case CsvTable::kPredicates:
        if (f.size() != 3) {
          return Error{pos.str() + ": expected 'subject_type,predicate,object_type', got '" + content + "'"};
        }
        config.admissible_predicates.push_back({f[0], f[1], f[2], pos});
        break;
      case CsvTable::kExclusive:
        if (f.size() < 2) {
          return Error{pos.str() + ": expected a group of at least two attributes 'a,b[,c...]', got '" +
                       content + "'"};
        }
        config.exclusive_attributes.push_back({f, pos});
        break;
    }
  }
  return Ok{};
}

}  // namespace sg
