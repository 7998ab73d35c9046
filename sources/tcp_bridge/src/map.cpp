// Map TOML -> Map. Every problem becomes a "file:line: ..." line; parsing
// goes on after an error so that one run reports them all.

#include "sg/bridge/map.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <system_error>
#include <utility>

#include <toml++/toml.h>

#include "sg/pose.hpp"
#include "sg/suggest.hpp"

namespace sg::bridge {

const char* to_string(GripperEncoding e) noexcept {
  switch (e) {
    case GripperEncoding::kNone:
      return "none";
    case GripperEncoding::kClosedFlag:
      return "closed_flag";
    case GripperEncoding::kOpenFlag:
      return "open_flag";
    case GripperEncoding::kOpening:
      return "opening";
  }
  return "?";
}

std::string Map::field_name(std::uint32_t index) const {
  if (time != TimeField::kNone) {
    if (index == 0) return "time";
  }
  static constexpr const char* kComponents[] = {"x", "y", "z", "rx", "ry", "rz", "gripper state"};
  for (std::size_t k = objects.size(); k-- > 0;) {
    if (index >= objects[k].first) {
      const std::uint32_t c = index - objects[k].first;
      return objects[k].id + " " + (c < 7 ? kComponents[c] : "?");
    }
  }
  return "?";
}

namespace {

const std::vector<std::string_view> kTopKeys = {"stream", "object"};
const std::vector<std::string_view> kStreamKeys = {"euler", "length_unit", "angle_unit", "time", "max_frame_bytes"};
const std::vector<std::string_view> kObjectKeys = {"id", "type", "gripper_state", "closed_below"};
const std::vector<std::string_view> kLengthUnits = {"m", "mm"};
const std::vector<std::string_view> kAngleUnits = {"rad", "deg"};
const std::vector<std::string_view> kTimeFields = {"none", "s", "ms"};
const std::vector<std::string_view> kEncodings = {"none", "closed_flag", "open_flag", "opening"};

std::string join(std::span<const std::string_view> words) {
  std::string out;
  for (const std::string_view w : words) {
    if (!out.empty()) out += ", ";
    out += w;
  }
  return out;
}

std::uint32_t line_of(const toml::node& n) { return n.source().begin.line; }

class Parser {
 public:
  Parser(std::string file, const CellConfig* cell) : file_(std::move(file)), cell_(cell) {}

  void error(std::uint32_t line, const std::string& message) {
    errors_.emplace_back(line, file_ + ":" + std::to_string(line) + ": " + message);
  }
  [[nodiscard]] bool failed() const { return !errors_.empty(); }
  [[nodiscard]] std::string message() {
    std::stable_sort(errors_.begin(), errors_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string out;
    for (const auto& e : errors_) {
      if (!out.empty()) out += '\n';
      out += e.second;
    }
    return out;
  }

  void check_keys(const toml::table& table, std::string_view where, const std::vector<std::string_view>& known) {
    for (auto&& [key, value] : table) {
      if (std::find(known.begin(), known.end(), key.str()) != known.end()) continue;
      const std::uint32_t line = key.source().begin.line ? key.source().begin.line : line_of(value);
      error(line, "unknown key '" + std::string(key.str()) + "' in " + std::string(where) +
                      did_you_mean(key.str(), known) + " (expected one of: " + join(known) + ")");
    }
  }

  // A string among `choices`, or an error.
  std::optional<std::string> choice(const toml::table& t, std::string_view key, std::string_view where,
                                    std::span<const std::string_view> choices) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    std::optional<std::string> v = n->value<std::string>();
    if (!v) {
      error(line_of(*n), std::string(where) + "." + std::string(key) + " must be a string, one of: " + join(choices));
      return std::nullopt;
    }
    if (std::find(choices.begin(), choices.end(), *v) == choices.end()) {
      error(line_of(*n), std::string(where) + "." + std::string(key) + " = \"" + *v + "\" is not known" +
                             did_you_mean(*v, choices) + "; expected one of: " + join(choices));
      return std::nullopt;
    }
    return v;
  }

  void parse_stream(const toml::table& t, Map& map) {
    check_keys(t, "[stream]", kStreamKeys);
    if (auto e = choice(t, "euler", "stream", euler_convention_names())) {
      map.euler_name = *e;
      map.euler = *euler_convention_named(*e);
    }
    if (auto u = choice(t, "length_unit", "stream", kLengthUnits)) map.metres_per_unit = *u == "mm" ? 0.001 : 1.0;
    if (auto u = choice(t, "angle_unit", "stream", kAngleUnits)) {
      map.radians_per_unit = *u == "deg" ? std::numbers::pi / 180.0 : 1.0;
    }
    if (auto f = choice(t, "time", "stream", kTimeFields)) {
      map.time = *f == "s" ? TimeField::kSeconds : *f == "ms" ? TimeField::kMilliseconds : TimeField::kNone;
    }
    if (const toml::node* n = t.get("max_frame_bytes")) {
      const std::optional<std::int64_t> v = n->value<std::int64_t>();
      if (!v || *v < 16 || static_cast<std::uint64_t>(*v) > kMaxFrameBytesLimit) {
        error(line_of(*n), "stream.max_frame_bytes must be an integer from 16 to " +
                               std::to_string(kMaxFrameBytesLimit) + " (bytes of one frame's payload)");
      } else {
        map.max_frame_bytes = static_cast<std::size_t>(*v);
      }
    }
  }

  void parse_object(const toml::table& t, Map& map) {
    MapObject o;
    o.line = line_of(t);
    check_keys(t, "[[object]]", kObjectKeys);
    const std::optional<std::string> id = t["id"].value<std::string>();
    if (!id) {
      error(o.line, t.contains("id") ? "[[object]] id must be a string (e.g. \"cube_1\")"
                                     : "[[object]] has no 'id'; expected id = \"NAME\" (e.g. \"cube_1\")");
    } else if (id->empty() || id->size() > kMaxIdLength) {
      error(line_of(*t.get("id")), "[[object]] id must have 1 to " + std::to_string(kMaxIdLength) + " characters");
    } else {
      o.id = *id;
      for (const MapObject& other : map.objects) {
        if (other.id == o.id) {
          error(line_of(*t.get("id")), "object '" + o.id + "' is listed twice (first on line " +
                                           std::to_string(other.line) + "); each object has one place in the frame");
        }
      }
    }
    const std::optional<std::string> type = t["type"].value<std::string>();
    const TypeConfig* cell_type = nullptr;
    if (!type || type->empty()) {
      error(o.line, "[[object]] " + (o.id.empty() ? std::string() : "'" + o.id + "' ") +
                        "needs type = \"TYPE\", a type of the cell (e.g. \"cube\", \"gripper\")");
    } else {
      o.type = *type;
      if (cell_ != nullptr) {
        cell_type = cell_->find_type(o.type);
        if (cell_type == nullptr) {
          std::vector<std::string_view> names;
          for (const TypeConfig& c : cell_->types) names.push_back(c.name);
          error(line_of(*t.get("type")), "object '" + o.id + "': unknown type '" + o.type + "'" +
                                             did_you_mean(o.type, names) + "; the cell " +
                                             cell_->source.string() + " has: " + join(names));
        }
      }
    }
    o.gripper = o.type == "gripper" ? GripperEncoding::kClosedFlag : GripperEncoding::kNone;
    if (auto g = choice(t, "gripper_state", "object", kEncodings)) {
      o.gripper = *g == "closed_flag" ? GripperEncoding::kClosedFlag
                  : *g == "open_flag" ? GripperEncoding::kOpenFlag
                  : *g == "opening"   ? GripperEncoding::kOpening
                                      : GripperEncoding::kNone;
    }
    if (const toml::node* n = t.get("closed_below")) {
      const std::optional<double> v = n->value<double>();
      if (o.gripper != GripperEncoding::kOpening) {
        error(line_of(*n), "object '" + o.id + "': closed_below applies only with gripper_state = \"opening\"");
      } else if (!v || !(*v > 0) || !std::isfinite(*v)) {
        error(line_of(*n), "object '" + o.id + "': closed_below must be a number > 0 (closed when the opening "
                                               "sent is below it, in the units it is sent in)");
      } else {
        o.closed_below = *v;
      }
    } else if (o.gripper == GripperEncoding::kOpening) {
      error(o.line, "object '" + o.id + "': gripper_state = \"opening\" needs closed_below = OPENING (closed when "
                                        "the opening sent is below it)");
    }
    if (cell_type != nullptr && !cell_type->is_gripper && o.gripper != GripperEncoding::kNone) {
      error(o.line, "object '" + o.id + "': type '" + o.type + "' is no gripper in " + cell_->source.string() +
                        ", so it sends no gripper state; set gripper_state = \"none\"");
    }
    map.objects.push_back(std::move(o));
  }

  void parse_document(const toml::table& root, Map& map) {
    check_keys(root, "the map", kTopKeys);
    if (const toml::node* s = root.get("stream")) {
      if (const toml::table* t = s->as_table()) {
        parse_stream(*t, map);
      } else {
        error(line_of(*s), "'stream' must be a table ([stream])");
      }
    }
    const toml::node* objects = root.get("object");
    if (objects == nullptr) {
      error(1, "the map lists no object; expected one [[object]] table per object, in frame order");
      return;
    }
    const toml::array* list = objects->as_array();
    if (list == nullptr || !list->is_array_of_tables()) {
      error(line_of(*objects), "'object' must be an array of tables ([[object]])");
      return;
    }
    for (const toml::node& n : *list) parse_object(*n.as_table(), map);
  }

 private:
  std::string file_;
  const CellConfig* cell_;
  std::vector<std::pair<std::uint32_t, std::string>> errors_;
};

}  // namespace

Expected<Map> parse_map(std::string_view text, const std::filesystem::path& source_name, const CellConfig* cell) {
  const std::string file = source_name.string();
  Parser parser(file, cell);
  Map map;
  map.source = source_name;
  try {
    const toml::table root = toml::parse(text, std::string_view(file));
    parser.parse_document(root, map);
  } catch (const toml::parse_error& e) {
    parser.error(e.source().begin.line, "TOML syntax error: " + std::string(e.description()));
  }
  if (parser.failed()) return Error{parser.message()};
  std::uint32_t next = map.time != TimeField::kNone ? 1 : 0;
  for (MapObject& o : map.objects) {
    o.first = next;
    next += 6 + (o.gripper != GripperEncoding::kNone ? 1 : 0);
  }
  map.numbers = next;
  return map;
}

Expected<Map> load_map(const std::filesystem::path& file, const CellConfig* cell) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) return Error{file.string() + ": is a directory; expected a map (TOML)"};
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    return Error{file.string() + ": cannot open the map (" + std::generic_category().message(errno) +
                 "); expected a readable TOML file"};
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{file.string() + ": cannot read the map (" + std::generic_category().message(errno) + ")"};
  return parse_map(text.str(), file, cell);
}

}  // namespace sg::bridge
