#include "sg/bridge/frame.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>

#include "sg/io/time_text.hpp"

namespace sg::bridge {

// ---------------------------------------------------------------- Deframer

Deframer::Deframer(Framing framing, std::size_t max_payload)
    : framing_(framing), max_payload_(std::max<std::size_t>(max_payload, 1)),
      buffer_(new char[std::max<std::size_t>(max_payload, 1)]) {}

void Deframer::reset() noexcept {
  used_ = 0;
  header_used_ = 0;
  length_ = 0;
  skip_left_ = 0;
  state_ = State::kHeader;
}

bool Deframer::mid_frame() const noexcept {
  if (framing_ == Framing::kNewline) return state_ != State::kSkipping && used_ > 0;
  return state_ == State::kPayload || (state_ == State::kHeader && header_used_ > 0);
}

std::uint64_t Deframer::pending_bytes() const noexcept {
  if (framing_ == Framing::kNewline) return state_ == State::kSkipping ? 0 : used_;
  if (state_ == State::kPayload) return 4 + used_;
  return state_ == State::kHeader ? header_used_ : 0;
}

std::uint64_t Deframer::expected_bytes() const noexcept {
  if (framing_ == Framing::kLength && state_ == State::kPayload) return 4 + length_;
  return 0;
}

Deframer::Event Deframer::next(std::string_view& bytes) noexcept {
  using Kind = Event::Kind;
  if (framing_ == Framing::kNewline) {
    while (!bytes.empty()) {
      const std::size_t nl = bytes.find('\n');
      if (state_ == State::kSkipping) {  // the rest of an oversized line
        if (nl == std::string_view::npos) {
          bytes = {};
          return {};
        }
        bytes.remove_prefix(nl + 1);
        state_ = State::kHeader;
        continue;
      }
      const std::size_t take = nl == std::string_view::npos ? bytes.size() : nl;
      if (take > max_payload_ - used_) {
        used_ = 0;
        if (nl == std::string_view::npos) {
          state_ = State::kSkipping;
          bytes = {};
        } else {
          bytes.remove_prefix(nl + 1);
        }
        return {Kind::kOversized, {}, 0};
      }
      std::memcpy(buffer_.get() + used_, bytes.data(), take);
      used_ += take;
      if (nl == std::string_view::npos) {
        bytes = {};
        return {};
      }
      bytes.remove_prefix(nl + 1);
      std::string_view line(buffer_.get(), used_);
      used_ = 0;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.empty()) continue;  // a blank line: nothing (a keep-alive)
      return {Kind::kFrame, line, 0};
    }
    return {};
  }

  while (!bytes.empty()) {
    switch (state_) {
      case State::kHeader: {
        const std::size_t take = std::min<std::size_t>(4 - header_used_, bytes.size());
        std::memcpy(header_ + header_used_, bytes.data(), take);
        header_used_ += take;
        bytes.remove_prefix(take);
        if (header_used_ < 4) return {};
        header_used_ = 0;
        length_ = (std::uint64_t{header_[0]} << 24) | (std::uint64_t{header_[1]} << 16) |
                  (std::uint64_t{header_[2]} << 8) | std::uint64_t{header_[3]};
        if (length_ == 0) continue;  // a heartbeat
        if (length_ > max_payload_) {
          skip_left_ = length_;
          state_ = State::kSkipping;
          return {Kind::kOversized, {}, length_};
        }
        used_ = 0;
        state_ = State::kPayload;
        break;
      }
      case State::kPayload: {
        const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(length_ - used_, bytes.size()));
        std::memcpy(buffer_.get() + used_, bytes.data(), take);
        used_ += take;
        bytes.remove_prefix(take);
        if (used_ < length_) return {};
        state_ = State::kHeader;
        return {Kind::kFrame, std::string_view(buffer_.get(), used_), 0};
      }
      case State::kSkipping: {
        const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(skip_left_, bytes.size()));
        skip_left_ -= take;
        bytes.remove_prefix(take);
        if (skip_left_ == 0) state_ = State::kHeader;
        break;
      }
    }
  }
  return {};
}

// ------------------------------------------------------------ parse_frame

namespace {

constexpr bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
constexpr bool ends_token(char c) noexcept { return is_space(c) || c == ',' || c == ']' || c == '['; }

// Components of an object's numbers, in frame order.
constexpr std::uint32_t kPerPose = 6;  // x y z rx ry rz

}  // namespace

const char* reason_name(FrameErrorKind kind) noexcept {
  switch (kind) {
    case FrameErrorKind::kOk:
      return "ok";
    case FrameErrorKind::kEmpty:
      return "empty";
    case FrameErrorKind::kTooFewNumbers:
    case FrameErrorKind::kTooManyNumbers:
      return "wrong count";
    case FrameErrorKind::kNotANumber:
      return "not a number";
    case FrameErrorKind::kNonFinite:
      return "non-finite";
    case FrameErrorKind::kBadGripperValue:
      return "bad gripper value";
    case FrameErrorKind::kSyntax:
      return "syntax";
    case FrameErrorKind::kTimeOutOfRange:
      return "time out of range";
    case FrameErrorKind::kCount:
      break;
  }
  return "?";
}

void prepare_frame(const Map& map, BridgeFrame& out) {
  out.has_time = map.time != TimeField::kNone;
  out.t_ns = 0;
  out.samples.assign(map.objects.size(), PoseSample{});
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    out.samples[i].id = map.objects[i].id;
    out.samples[i].type = map.objects[i].type;
  }
}

FrameError parse_frame(std::string_view payload, const Map& map, BridgeFrame& out) noexcept {
  FrameError err;
  const std::size_t n = payload.size();
  std::size_t i = 0;
  auto skip_space = [&] {
    while (i < n && is_space(payload[i])) ++i;
  };
  auto syntax = [&](std::size_t at, const char* detail) {
    err.kind = FrameErrorKind::kSyntax;
    err.token_offset = at;
    err.token_length = at < n ? 1 : 0;
    err.detail = detail;
    return err;
  };

  skip_space();
  bool bracket = false;
  if (i < n && payload[i] == '[') {
    bracket = true;
    ++i;
  }

  const bool has_time = map.time != TimeField::kNone;
  std::uint32_t count = 0;         // numbers read
  std::size_t object = 0;          // the object the next pose number belongs to
  std::uint32_t component = 0;     // its component: 0-5 pose, 6 gripper state
  double angles[3] = {0, 0, 0};
  bool need_number = false;        // after a comma
  bool closed_bracket = false;
  bool value_error = false;        // err holds the first bad value

  while (true) {
    skip_space();
    if (i >= n) break;
    if (payload[i] == ']') {
      if (!bracket) return syntax(i, "a ']' without '['");
      if (need_number) return syntax(i, "a ',' before ']'");
      closed_bracket = true;
      ++i;
      skip_space();
      if (i < n) return syntax(i, "characters after ']'");
      break;
    }
    if (payload[i] == ',') {
      if (count == 0 || need_number) return syntax(i, "an empty field (',' with no number before it)");
      need_number = true;
      ++i;
      continue;
    }
    if (payload[i] == '[') return syntax(i, "a second '['");
    // A token: up to the next separator.
    const std::size_t start = i;
    while (i < n && !ends_token(payload[i])) ++i;
    const std::size_t length = i - start;
    need_number = false;
    const std::uint32_t index = count++;
    // Too many, or a bad value seen already: only counted to the end (a
    // wrong count is the first thing to say; it makes field names moot).
    if (index >= map.numbers || value_error) continue;

    const char* first = payload.data() + start;
    const char* last = first + length;
    if (first < last && *first == '+' && last - first > 1 && first[1] != '-' && first[1] != '+') ++first;
    double v = 0;
    const auto [end, ec] = std::from_chars(first, last, v, std::chars_format::general);
    err.field = index;
    err.token_offset = start;
    err.token_length = length;
    if (ec == std::errc::result_out_of_range || (ec == std::errc() && end == last && !std::isfinite(v))) {
      err.kind = FrameErrorKind::kNonFinite;
      value_error = true;
      continue;
    }
    if (ec != std::errc() || end != last) {
      err.kind = FrameErrorKind::kNotANumber;
      value_error = true;
      continue;
    }

    if (has_time && index == 0) {
      // From the text, not from v: an epoch time (1.7e9 s, 1.7e12 ms) is
      // not a double to the nanosecond.
      const io::ParsedTime t = io::parse_time_ns(
          std::string_view(first, static_cast<std::size_t>(last - first)),
          map.time == TimeField::kMilliseconds ? io::kMillisecondsDigits : io::kSecondsDigits);
      if (!t.ok()) {
        // from_chars took the text, so only the range can be wrong.
        err.kind = t.status == io::TimeTextStatus::kOutOfRange ? FrameErrorKind::kTimeOutOfRange
                                                                : FrameErrorKind::kNotANumber;
        value_error = true;
        continue;
      }
      out.t_ns = t.ns;
      continue;
    }
    const MapObject& o = map.objects[object];
    PoseSample& s = out.samples[object];
    if (component < 3) {
      s.position[component] = v * map.metres_per_unit;
    } else if (component < kPerPose) {
      angles[component - 3] = v * map.radians_per_unit;
    } else {  // the gripper state
      constexpr std::int8_t kOpen = 0, kClosed = 1, kUnknown = -1;
      std::int8_t closed = kUnknown;
      switch (o.gripper) {
        case GripperEncoding::kClosedFlag:
          closed = v == 0 ? kOpen : v == 1 ? kClosed : kUnknown;
          break;
        case GripperEncoding::kOpenFlag:
          closed = v == 1 ? kOpen : v == 0 ? kClosed : kUnknown;
          break;
        case GripperEncoding::kOpening:
          closed = v < 0 ? kUnknown : (v < o.closed_below ? kClosed : kOpen);
          break;
        case GripperEncoding::kNone:
          break;
      }
      if (closed < 0) {
        err.kind = FrameErrorKind::kBadGripperValue;
        err.value = v;
        value_error = true;
        continue;
      }
      s.closed = closed;
    }
    ++component;
    if (component == kPerPose) s.orientation = quaternion_from_euler(map.euler, angles[0], angles[1], angles[2]);
    const std::uint32_t per_object = kPerPose + (o.gripper != GripperEncoding::kNone ? 1u : 0u);
    if (component == per_object) {
      component = 0;
      ++object;
    }
  }
  if (need_number) return syntax(n, "a ',' at the end");
  if (bracket && !closed_bracket) return syntax(n, "a '[' without ']'");
  if (count != map.numbers) {
    err = FrameError{};
    err.count = count;
    err.kind = count == 0                ? FrameErrorKind::kEmpty
               : count < map.numbers     ? FrameErrorKind::kTooFewNumbers
                                         : FrameErrorKind::kTooManyNumbers;
    return err;
  }
  if (value_error) return err;
  out.has_time = has_time;
  return FrameError{};
}

std::string describe(const FrameError& error, const Map& map, std::string_view payload) {
  auto token = [&] {
    std::string_view t = error.token_offset <= payload.size() ? payload.substr(error.token_offset, error.token_length)
                                                              : std::string_view{};
    std::string s(t.substr(0, 40));
    if (t.size() > 40) s += "...";
    return "'" + s + "'";
  };
  auto number = [&] {
    return "number " + std::to_string(error.field + 1) + " of " + std::to_string(map.numbers) + " (" +
           map.field_name(error.field) + ")";
  };
  switch (error.kind) {
    case FrameErrorKind::kOk:
      return "ok";
    case FrameErrorKind::kEmpty:
      return "no numbers; expected " + std::to_string(map.numbers);
    case FrameErrorKind::kTooFewNumbers:
    case FrameErrorKind::kTooManyNumbers:
      return std::to_string(error.count) + " numbers; the map wants " + std::to_string(map.numbers) + " (" +
             std::string(map.time != TimeField::kNone ? "time, then " : "") +
             "per object x y z rx ry rz, and a gripper state where the map says so)";
    case FrameErrorKind::kNotANumber:
      return number() + ": not a number: " + token();
    case FrameErrorKind::kNonFinite:
      return number() + ": not a finite number: " + token();
    case FrameErrorKind::kBadGripperValue: {
      const MapObject* o = nullptr;
      for (const MapObject& m : map.objects) {
        if (error.field >= m.first) o = &m;
      }
      std::string want = "a gripper state";
      if (o != nullptr) {
        switch (o->gripper) {
          case GripperEncoding::kClosedFlag:
            want = "0 (open) or 1 (closed)";
            break;
          case GripperEncoding::kOpenFlag:
            want = "1 (open) or 0 (closed)";
            break;
          case GripperEncoding::kOpening:
            want = "an opening >= 0";
            break;
          case GripperEncoding::kNone:
            break;
        }
      }
      return number() + ": " + token() + " is not " + want;
    }
    case FrameErrorKind::kSyntax:
      return "at byte " + std::to_string(error.token_offset + 1) + ": " + error.detail;
    case FrameErrorKind::kTimeOutOfRange:
      return number() + ": " + token() + " " + io::describe(io::TimeTextStatus::kOutOfRange);
    case FrameErrorKind::kCount:
      break;
  }
  return "?";
}

}  // namespace sg::bridge
