// libFuzzer target: sg-bridge-tcp's reading of a TCP stream (docs/BRIDGE.md),
// bytes to pose samples. The first byte chooses the framing (bit 0: length
// prefix, else newline) and how the rest is cut into reads (bits 1-7: the
// chunk size), as a socket may deliver it; each frame goes through
// parse_frame() with the thesis cell's map (sources/pyrep).
// Properties beyond "no crash, no undefined behaviour": no payload is longer
// than the maximum; a frame parse_frame() accepts gives samples the engine's
// own check accepts (finite, unit quaternions) and, with a time field, a
// time whose exact text reads back to the same nanosecond.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string_view>

#include "sg/bridge/frame.hpp"
#include "sg/bridge/map.hpp"
#include "sg/pose.hpp"
#include "sg/io/time_text.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

constexpr std::size_t kMaxPayload = 4096;

const sg::bridge::Map& thesis_map() {
  static const std::optional<sg::bridge::Map> map = [] {
    sg::Expected<sg::bridge::Map> m = sg::bridge::load_map(SG_FUZZ_BRIDGE_MAP, nullptr);
    if (!m) std::abort();
    return std::optional<sg::bridge::Map>(std::move(m.value()));
  }();
  return *map;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const sg::bridge::Map& map = thesis_map();
  const auto framing = (data[0] & 1) ? sg::bridge::Framing::kLength : sg::bridge::Framing::kNewline;
  const std::size_t chunk = 1 + (data[0] >> 1);
  sg::bridge::Deframer deframer(framing, kMaxPayload);
  sg::bridge::BridgeFrame frame;
  sg::bridge::prepare_frame(map, frame);
  const std::string_view stream(reinterpret_cast<const char*>(data + 1), size - 1);
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    std::string_view bytes = stream.substr(at, chunk);
    while (true) {
      const sg::bridge::Deframer::Event e = deframer.next(bytes);
      if (e.kind == sg::bridge::Deframer::Event::Kind::kNone) break;
      if (e.kind != sg::bridge::Deframer::Event::Kind::kFrame) continue;
      check(e.payload.size() <= kMaxPayload);
      const sg::bridge::FrameError error = sg::bridge::parse_frame(e.payload, map, frame);
      if (error) {
        check(!sg::bridge::describe(error, map, e.payload).empty());
        continue;
      }
      if (frame.has_time) {
        const sg::io::ParsedTime back = sg::io::parse_time_ns(sg::io::exact_seconds_text(frame.t_ns));
        check(back.status == sg::io::TimeTextStatus::kExact && back.ns == frame.t_ns);
      }
      for (const sg::PoseSample& s : frame.samples) check(sg::validate_sample(s) == sg::SampleError::kOk);
    }
  }
  return 0;
}
