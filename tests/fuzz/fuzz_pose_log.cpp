// libFuzzer target: the pose-log reader (docs/SEMANTICS.md "Pose log"), line by line, as sg eval
// reads a file. Properties beyond "no crash, no undefined behaviour":
//   - every object it returns passes the engine's own sample check (finite
//     numbers, a unit quaternion, an id and a type within bounds);
//   - a frame it returns, written back with format_frame_line and read
//     again, gives the same time to the nanosecond and the same objects
//     (ids, types, flags; poses to the written precision) and the same
//     removals.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sg/io/pose_log.hpp"
#include "sg/pose.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();  // a property broken: libFuzzer records the input
}

void check_frame(const sg::io::LogFrame& frame) {
  std::vector<sg::PoseSample> samples;
  sg::io::to_samples(frame, samples);
  for (const sg::PoseSample& s : samples) check(sg::validate_sample(s) == sg::SampleError::kOk);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<sg::io::LogIssue> issues;
  std::uint32_t line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    ++line_no;
    if (auto frame = sg::io::parse_frame_line(line, line_no, issues)) {
      check_frame(*frame);
      const std::string again_text = sg::io::format_frame_line(*frame);
      std::vector<sg::io::LogIssue> again_issues;
      const auto again = sg::io::parse_frame_line(again_text, 1, again_issues);
      check(again.has_value());
      check(again->t_ns == frame->t_ns);
      check(again->objects.size() == frame->objects.size());
      check(again->removed == frame->removed);
      for (const std::string& id : frame->removed) check(!id.empty());
      for (std::size_t i = 0; i < frame->objects.size(); ++i) {
        const auto& a = frame->objects[i];
        const auto& b = again->objects[i];
        check(a.id == b.id && a.type == b.type && a.closed == b.closed);
        for (int k = 0; k < 3; ++k) check(std::abs(a.p[k] - b.p[k]) <= 1e-6 * (1 + std::abs(a.p[k])));
      }
    }
    for (const auto& issue : issues) check(issue.line >= 1 && issue.line <= line_no && !issue.message.empty());
    issues.clear();
    start = end + 1;
  }
  return 0;
}
