// Map TOML -> Map, on the reader layer (sg/config/toml_reader.hpp). Every
// problem becomes a "file:line: ..." line; parsing goes on after an error so
// that one run reports them all.

#include "sg/bridge/map.hpp"

#include <algorithm>
#include <numbers>
#include <utility>

#include "sg/config/toml_reader.hpp"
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

using config::index_of;
using config::join;
using config::line_of;
using config::Range;
using config::TomlReader;

const std::vector<std::string_view> kTopKeys = {"stream", "object"};
const std::vector<std::string_view> kStreamKeys = {"euler", "length_unit", "angle_unit", "time", "max_frame_bytes"};
const std::vector<std::string_view> kObjectKeys = {"id", "type", "gripper_state", "closed_below"};
const std::vector<std::string_view> kLengthUnits = {"m", "mm"};
const std::vector<std::string_view> kAngleUnits = {"rad", "deg"};
const std::vector<std::string_view> kTimeFields = {"none", "s", "ms"};
const std::vector<std::string_view> kEncodings = {"none", "closed_flag", "open_flag", "opening"};

class Parser {
 public:
  Parser(TomlReader& reader, const CellConfig* cell) : r_(reader), cell_(cell) {}

  void parse_document(const toml::table& root, Map& map) {
    r_.check_keys(root, "", kTopKeys);
    if (const toml::node* s = root.get("stream")) {
      if (const toml::table* t = r_.table(*s, "stream")) parse_stream(*t, map);
    }
    const toml::node* objects = root.get("object");
    if (objects == nullptr) {
      r_.error(1, "object", "missing: the map lists no object; expected one [[object]] table per object, in frame order");
      return;
    }
    if (const toml::array* list = r_.tables(*objects, "object")) {
      for (std::size_t i = 0; i < list->size(); ++i) parse_object(*(*list)[i].as_table(), index_of("object", i), map);
    }
  }

 private:
  // t[key], one of `choices`, if written and valid.
  std::optional<std::string> choice(const toml::table& t, std::string_view prefix, std::string_view key,
                                    std::string_view noun, std::span<const std::string_view> choices) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    return r_.choice(*n, config::field_of(prefix, key), noun, choices);
  }

  void parse_stream(const toml::table& t, Map& map) {
    r_.check_keys(t, "stream", kStreamKeys);
    if (auto e = choice(t, "stream", "euler", "convention", euler_convention_names())) {
      map.euler_name = *e;
      map.euler = *euler_convention_named(*e);
    }
    if (auto u = choice(t, "stream", "length_unit", "unit", kLengthUnits)) map.metres_per_unit = *u == "mm" ? 0.001 : 1.0;
    if (auto u = choice(t, "stream", "angle_unit", "unit", kAngleUnits)) {
      map.radians_per_unit = *u == "deg" ? std::numbers::pi / 180.0 : 1.0;
    }
    if (auto f = choice(t, "stream", "time", "time field", kTimeFields)) {
      map.time = *f == "s" ? TimeField::kSeconds : *f == "ms" ? TimeField::kMilliseconds : TimeField::kNone;
    }
    if (const toml::node* n = t.get("max_frame_bytes")) {
      const Range bytes = Range::closed(16, static_cast<double>(kMaxFrameBytesLimit));
      if (auto v = r_.integer(*n, "stream.max_frame_bytes", bytes, "bytes")) map.max_frame_bytes = static_cast<std::size_t>(*v);
    }
  }

  // The id: a string of 1 to kMaxIdLength characters, listed once.
  void parse_id(const toml::table& t, const std::string& at, const Map& map, MapObject& o) {
    const toml::node* n = r_.required(t, at, "id", "the object's name, e.g. id = \"cube_1\"");
    std::optional<std::string> id = n != nullptr ? r_.string(*n, at + ".id") : std::nullopt;
    if (!id) return;
    if (id->empty() || id->size() > kMaxIdLength) {
      r_.error(*n, "", "[[object]] id must have 1 to " + std::to_string(kMaxIdLength) + " characters");
      return;
    }
    o.id = std::move(*id);
    for (const MapObject& other : map.objects) {
      if (other.id == o.id) {
        r_.error(*n, "", "object '" + o.id + "' is listed twice (first on line " + std::to_string(other.line) +
                             "); each object has one place in the frame");
      }
    }
  }

  // The type, checked against the cell if there is one.
  const TypeConfig* parse_type(const toml::table& t, const std::string& at, MapObject& o) {
    const toml::node* n = r_.required(t, at, "type", "a type of the cell, e.g. type = \"cube\" or \"gripper\"");
    std::optional<std::string> type = n != nullptr ? r_.string(*n, at + ".type") : std::nullopt;
    if (!type) return nullptr;
    if (type->empty()) {
      r_.error(*n, "", "object '" + o.id + "': the type is empty; expected a type of the cell (e.g. \"cube\", \"gripper\")");
      return nullptr;
    }
    o.type = std::move(*type);
    if (cell_ == nullptr) return nullptr;
    const TypeConfig* cell_type = cell_->find_type(o.type);
    if (cell_type == nullptr) {
      std::vector<std::string_view> names;
      for (const TypeConfig& c : cell_->types) names.push_back(c.name);
      r_.error(*n, "", "object '" + o.id + "': unknown type '" + o.type + "'" + did_you_mean(o.type, names) +
                           "; the cell " + cell_->source.string() + " has: " + join(names));
    }
    return cell_type;
  }

  // How the gripper state is sent, and closed_below for an opening.
  void parse_gripper(const toml::table& t, const std::string& at, MapObject& o) {
    o.gripper = o.type == "gripper" ? GripperEncoding::kClosedFlag : GripperEncoding::kNone;
    if (auto g = choice(t, at, "gripper_state", "encoding", kEncodings)) {
      o.gripper = *g == "closed_flag" ? GripperEncoding::kClosedFlag
                  : *g == "open_flag" ? GripperEncoding::kOpenFlag
                  : *g == "opening"   ? GripperEncoding::kOpening
                                      : GripperEncoding::kNone;
    }
    if (const toml::node* n = t.get("closed_below")) {
      if (o.gripper != GripperEncoding::kOpening) {
        r_.error(*n, "", "object '" + o.id + "': closed_below applies only with gripper_state = \"opening\"");
      } else if (auto v = r_.number(*n, at + ".closed_below", Range::above(0), "(in the units the opening is sent in)")) {
        o.closed_below = *v;
      }
    } else if (o.gripper == GripperEncoding::kOpening) {
      r_.error(o.line, "", "object '" + o.id + "': gripper_state = \"opening\" needs closed_below = OPENING (closed when "
                                               "the opening sent is below it)");
    }
  }

  void parse_object(const toml::table& t, const std::string& at, Map& map) {
    MapObject o;
    o.line = line_of(t);
    r_.check_keys(t, at, kObjectKeys);
    parse_id(t, at, map, o);
    const TypeConfig* cell_type = parse_type(t, at, o);
    parse_gripper(t, at, o);
    if (cell_type != nullptr && !cell_type->is_gripper && o.gripper != GripperEncoding::kNone) {
      r_.error(o.line, "", "object '" + o.id + "': type '" + o.type + "' is no gripper in " + cell_->source.string() +
                               ", so it sends no gripper state; set gripper_state = \"none\"");
    }
    map.objects.push_back(std::move(o));
  }

  TomlReader& r_;
  const CellConfig* cell_;
};

}  // namespace

Expected<Map> parse_map(std::string_view text, const std::filesystem::path& source_name, const CellConfig* cell) {
  TomlReader reader(source_name, config::ErrorPolicy::kCollect);
  Map map;
  map.source = source_name;
  if (const std::optional<toml::table> root = reader.parse(text)) Parser(reader, cell).parse_document(*root, map);
  if (reader.failed()) return Error{reader.message()};
  std::uint32_t next = map.time != TimeField::kNone ? 1 : 0;
  for (MapObject& o : map.objects) {
    o.first = next;
    next += 6 + (o.gripper != GripperEncoding::kNone ? 1 : 0);
  }
  map.numbers = next;
  return map;
}

Expected<Map> load_map(const std::filesystem::path& file, const CellConfig* cell) {
  const Expected<std::string> text = config::read_toml_file(file, "the map");
  if (!text) return text.error();
  return parse_map(*text, file, cell);
}

}  // namespace sg::bridge
