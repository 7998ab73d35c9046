#include "sg/io/pose_log.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unordered_set>
#include <utility>

#include "sg/number_text.hpp"
#include "sg/io/time_text.hpp"

namespace sg::io {
namespace {

using nlohmann::json;

// Builds the value json::parse would build, and keeps the text of the
// frame's "t" as the parser read it: a double cannot hold an epoch time
// (t ~ 1.7e9 s) to the nanosecond, and json::parse keeps only the double.
class FrameSax final : public nlohmann::json_sax<json> {
 public:
  // Builds into `root`, which the caller owns: a json member would give this
  // class a destructor that clang-tidy cannot prove free of exceptions.
  explicit FrameSax(json& root) : root_(root) {}

  std::optional<std::string> t_text;  // the top-level "t", when it is a number

  bool null() override { return add(nullptr); }
  bool boolean(bool v) override { return add(v); }
  bool number_integer(number_integer_t v) override {
    number_text_ = std::to_string(v);
    return add(v);
  }
  bool number_unsigned(number_unsigned_t v) override {
    number_text_ = std::to_string(v);
    return add(v);
  }
  bool number_float(number_float_t v, const string_t& text) override {
    number_text_ = text;
    return add(v);
  }
  bool string(string_t& v) override { return add(std::move(v)); }
  bool binary(binary_t& v) override { return add(json::binary(std::move(v))); }  // not in JSON text
  bool start_object(std::size_t /*elements*/) override { return open(json::object()); }
  bool key(string_t& k) override {
    key_ = std::move(k);
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t /*elements*/) override { return open(json::array()); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t /*position*/, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& /*error*/) override {
    return false;
  }

 private:
  // Places v where the parser stands: the root, the next array element, or
  // the value of the last key (a repeated key keeps the last value, as
  // json::parse does). Returns where it went.
  json* place(json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json& parent = *stack_.back();
    if (parent.is_array()) {
      parent.push_back(std::move(v));
      return &parent.back();
    }
    if (stack_.size() == 1 && key_ == "t") t_text = std::exchange(number_text_, std::nullopt);
    json& slot = parent[key_];
    slot = std::move(v);
    return &slot;
  }
  bool add(json v) {
    place(std::move(v));
    number_text_.reset();
    return true;
  }
  bool open(json v) {
    stack_.push_back(place(std::move(v)));
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  json& root_;
  std::vector<json*> stack_;  // the open objects and arrays, innermost last
  std::string key_;
  std::optional<std::string> number_text_;  // the text of the number being placed
};

// Many sources (Python's json module among them) write NaN, Infinity and
// -Infinity, which JSON has not, and a number like 1e999 overflows the JSON
// parser. Turn them into null outside strings, so that only the object
// holding one is refused, not its whole frame.
std::string neutralise_non_finite(std::string_view line) {
  std::string out;
  out.reserve(line.size());
  bool in_string = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < line.size()) {
        out += line[++i];
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      std::size_t end = i + 1;
      while (end < line.size() && (std::isdigit(static_cast<unsigned char>(line[end])) || line[end] == '.' ||
                                   line[end] == 'e' || line[end] == 'E' || line[end] == '+' || line[end] == '-')) {
        ++end;
      }
      const std::string number(line.substr(i, end - i));
      if (number != "-") {
        const double v = std::strtod(number.c_str(), nullptr);
        out += std::isfinite(v) ? number : std::string("null");
        i = end - 1;
        continue;
      }
    }
    bool replaced = false;
    for (const std::string_view token : {"-Infinity", "Infinity", "NaN"}) {
      if (line.substr(i, token.size()) == token) {
        out += "null";
        i += token.size() - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += c;
  }
  return out;
}

// Reads n finite numbers from j into out, or says what is wrong.
template <std::size_t N>
bool read_numbers(const json& o, const char* key, std::array<double, N>& out, std::string& why) {
  const auto it = o.find(key);
  if (it == o.end()) {
    why = std::string("missing \"") + key + "\"";
    return false;
  }
  if (!it->is_array() || it->size() != N) {
    why = std::string("\"") + key + "\" must be an array of " + std::to_string(N) + " numbers";
    return false;
  }
  for (std::size_t i = 0; i < N; ++i) {
    const json& v = (*it)[i];
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      why = std::string("\"") + key + "\"[" + std::to_string(i) + "] is not a finite number";
      return false;
    }
    out[i] = v.get<double>();
  }
  return true;
}

std::optional<LogObject> parse_object(const json& o, std::string& why) {
  if (!o.is_object()) {
    why = "an object entry must be a JSON object";
    return std::nullopt;
  }
  LogObject obj;
  const auto id = o.find("id");
  if (id == o.end() || !id->is_string() || id->get_ref<const std::string&>().empty()) {
    why = "missing or empty \"id\" (a string)";
    return std::nullopt;
  }
  obj.id = id->get<std::string>();
  const auto type = o.find("type");
  if (type == o.end() || !type->is_string() || type->get_ref<const std::string&>().empty()) {
    why = "missing or empty \"type\" (a string)";
    return std::nullopt;
  }
  obj.type = type->get<std::string>();
  if (!read_numbers(o, "p", obj.p, why) || !read_numbers(o, "q", obj.q, why)) return std::nullopt;
  if (const auto closed = o.find("closed"); closed != o.end()) {
    if (!closed->is_boolean()) {
      why = "\"closed\" must be true or false";
      return std::nullopt;
    }
    obj.closed = closed->get<bool>() ? 1 : 0;
  }
  PoseSample sample;
  sample.id = obj.id;
  sample.type = obj.type;
  sample.position = obj.p;
  sample.orientation = obj.q;
  if (const SampleError e = validate_sample(sample); e != SampleError::kOk) {
    why = describe(e);
    if (e == SampleError::kUnnormalisedQuaternion) {
      const double n = std::sqrt(obj.q[0] * obj.q[0] + obj.q[1] * obj.q[1] + obj.q[2] * obj.q[2] + obj.q[3] * obj.q[3]);
      why += " (norm " + std::to_string(n) + "; [x, y, z, w] of norm 1 expected)";
    }
    return std::nullopt;
  }
  const double n = std::sqrt(obj.q[0] * obj.q[0] + obj.q[1] * obj.q[1] + obj.q[2] * obj.q[2] + obj.q[3] * obj.q[3]);
  for (double& v : obj.q) v /= n;
  return obj;
}

}  // namespace

std::optional<LogFrame> parse_frame_line(std::string_view line, std::uint32_t line_no,
                                         std::vector<LogIssue>& issues) {
  json j;
  FrameSax sax(j);
  if (!json::sax_parse(neutralise_non_finite(line), &sax)) {
    issues.push_back({line_no, "not valid JSON (a truncated or malformed line); frame skipped"});
    return std::nullopt;
  }
  if (!j.is_object()) {
    issues.push_back({line_no, "a frame must be a JSON object {\"t\": ..., \"objects\": [...]}; frame skipped"});
    return std::nullopt;
  }
  LogFrame frame;
  frame.line = line_no;
  const auto t = j.find("t");
  if (t == j.end() || !t->is_number() || !sax.t_text) {
    issues.push_back({line_no, "missing or non-finite \"t\" (seconds); frame skipped"});
    return std::nullopt;
  }
  const ParsedTime t_ns = parse_time_ns(*sax.t_text);
  if (!t_ns.ok()) {
    const std::string shown = sax.t_text->size() > 40 ? sax.t_text->substr(0, 40) + "..." : *sax.t_text;
    issues.push_back({line_no, "\"t\": " + shown + " " + describe(t_ns.status) + "; frame skipped"});
    return std::nullopt;
  }
  frame.t_ns = t_ns.ns;
  const auto objects = j.find("objects");
  if (objects == j.end() || !objects->is_array()) {
    issues.push_back({line_no, "missing \"objects\" array; frame skipped"});
    return std::nullopt;
  }
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < objects->size(); ++i) {
    std::string why;
    std::optional<LogObject> obj = parse_object((*objects)[i], why);
    const std::string which = "object " + std::to_string(i) +
                              (obj ? " ('" + obj->id + "')"
                                   : ((*objects)[i].is_object() && (*objects)[i].contains("id") &&
                                              (*objects)[i]["id"].is_string()
                                          ? " ('" + (*objects)[i]["id"].get<std::string>() + "')"
                                          : std::string()));
    if (!obj) {
      issues.push_back({line_no, which + ": " + why + "; object skipped"});
      continue;
    }
    if (!seen.insert(obj->id).second) {
      issues.push_back({line_no, which + ": id appears twice in this frame; the second is skipped"});
      continue;
    }
    frame.objects.push_back(std::move(*obj));
  }
  if (const auto gone = j.find("removed"); gone != j.end()) {
    if (!gone->is_array()) {
      issues.push_back({line_no, "\"removed\" must be an array of ids (strings); removals skipped"});
      return frame;
    }
    std::unordered_set<std::string> listed;
    for (std::size_t i = 0; i < gone->size(); ++i) {
      const json& id = (*gone)[i];
      if (!id.is_string() || id.get_ref<const std::string&>().empty()) {
        issues.push_back({line_no, "\"removed\"[" + std::to_string(i) + "] is not an id (a non-empty string); skipped"});
        continue;
      }
      if (!listed.insert(id.get<std::string>()).second) {
        issues.push_back({line_no, "\"removed\"[" + std::to_string(i) + "] ('" + id.get<std::string>() +
                                       "') appears twice in this frame; the second is skipped"});
        continue;
      }
      frame.removed.push_back(id.get<std::string>());
    }
  }
  return frame;
}

Expected<std::vector<LogFrame>> read_pose_log(const std::filesystem::path& file, std::vector<LogIssue>& issues) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string() + ": cannot read the pose log (does the file exist?)"};
  std::vector<LogFrame> frames;
  std::string line;
  std::uint32_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::optional<LogFrame> frame = parse_frame_line(line, line_no, issues);
    if (!frame) continue;
    if (!frames.empty() && frame->t_ns < frames.back().t_ns) {
      issues.push_back({line_no, "t = " + exact_seconds_text(frame->t_ns) + " goes back in time (previous frame t = " +
                                     exact_seconds_text(frames.back().t_ns) + "); frame skipped"});
      continue;
    }
    frames.push_back(std::move(*frame));
  }
  if (in.bad()) return Error{file.string() + ": read error"};
  return frames;
}

namespace {
// A string as JSON, whatever its bytes: invalid UTF-8 becomes U+FFFD (a
// recorder writes what a peer sent, and must not stop on it).
std::string json_text(const std::string& s) { return json(s).dump(-1, ' ', false, json::error_handler_t::replace); }
}  // namespace

std::string format_frame_line(const LogFrame& frame) {
  std::string out = "{\"t\": ";
  append_exact_seconds(out, frame.t_ns);
  out += ", \"objects\": [";
  for (std::size_t i = 0; i < frame.objects.size(); ++i) {
    const LogObject& o = frame.objects[i];
    out += i == 0 ? "{\"id\": " : ", {\"id\": ";
    out += json_text(o.id);
    out += ", \"type\": ";
    out += json_text(o.type);
    out += ", \"p\": [";
    for (std::size_t k = 0; k < 3; ++k) {
      if (k != 0) out += ", ";
      append_fixed(out, o.p[k], 6);
    }
    out += "], \"q\": [";
    for (std::size_t k = 0; k < 4; ++k) {
      if (k != 0) out += ", ";
      append_fixed(out, o.q[k], 9);
    }
    out += "]";
    if (o.closed >= 0) out += o.closed ? ", \"closed\": true" : ", \"closed\": false";
    out += "}";
  }
  out += "]";
  if (!frame.removed.empty()) {
    out += ", \"removed\": [";
    for (std::size_t i = 0; i < frame.removed.size(); ++i) {
      if (i != 0) out += ", ";
      out += json_text(frame.removed[i]);
    }
    out += "]";
  }
  out += "}";
  return out;
}

void to_samples(const LogFrame& frame, std::vector<PoseSample>& out) {
  out.clear();
  for (const LogObject& o : frame.objects) {
    PoseSample s;
    s.id = o.id;
    s.type = o.type;
    s.position = o.p;
    s.orientation = o.q;
    s.closed = o.closed;
    out.push_back(s);
  }
}

}  // namespace sg::io
