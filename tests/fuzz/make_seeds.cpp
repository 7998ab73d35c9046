// Writes the seed corpus of fuzz_pose_sample: rt/sg/<cell>/poses samples as
// CDR, in the target's input form (encoding byte, 16-bit length, payload),
// from frames of the thesis cell — well-formed, with bad numbers, unknown
// types, names sgd refuses (too long, not printable UTF-8), removals, a cell
// over capacity — in XCDR1 and XCDR2 (native byte order; the fuzzer flips
// the byte-order bit itself). Run by hand whenever the message changes; its
// output is kept in tests/fuzz/corpus/pose_sample/.
//   sg_fuzz_make_seeds DIR

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "cdr_type.hpp"
#include "sg/dds/dds_edge.hpp"

namespace {

using sg::io::LogFrame;
using sg::io::LogObject;

constexpr const char* kSource = "camera_1";

std::vector<std::uint8_t> framed(const std::vector<std::uint8_t>& payload, std::uint8_t encoding) {
  std::vector<std::uint8_t> out = {encoding, static_cast<std::uint8_t>(payload.size() & 0xff),
                                   static_cast<std::uint8_t>((payload.size() >> 8) & 0xff)};
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: sg_fuzz_make_seeds DIR\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  const double nan = std::nan("");
  const LogObject gripper{"gripper_1", "gripper", {0, -0.2, 0.3}, {0, 0, 0, 1}, 0};
  const LogObject cube_1{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1};
  const LogObject cube_2{"cube_2", "cube", {0.2, 0, 0.025}, {0, 0, 0, 1}, -1};
  const LogObject cone_1{"cone_1", "cone", {0.4, 0, 0.025}, {0, 0, 0, 1}, -1};
  LogObject on_top = cube_1;
  on_top.p = {0.2, 0, 0.075};
  LogObject held = cube_1;
  held.p = {0.2, 0, 0.1};
  LogObject grasping = gripper;
  grasping.p = {0.2, 0, 0.1};
  grasping.closed = 1;
  LogObject tilted = cone_1;
  tilted.q = {0.7071067811865476, 0, 0, 0.7071067811865476};
  LogObject bad_nan = cube_2;
  bad_nan.p[1] = nan;
  LogObject bad_q = cube_2;
  bad_q.q = {0, 0, 0, 3};
  LogObject unknown = cube_2;
  unknown.id = "pyramid_1";
  unknown.type = "pyramid";
  // Names are unbounded strings on the wire: sgd refuses the ones that are
  // longer than 63 bytes or not printable UTF-8, object by object.
  LogObject long_id = cube_2;
  long_id.id = "cube_" + std::string(64, 'x');
  LogObject bad_utf8 = cube_2;
  bad_utf8.id = "cube_\xc3\x28";
  LogObject control = cube_2;
  control.id = "cube_\x1b[2J";
  LogObject bad_type = cube_2;
  bad_type.id = "cube_5";
  bad_type.type = "cu\xff" "be";
  // Removals: cube_2 leaves; cone_1 leaves and comes back in the same frame
  // as a cube; an id never seen leaves.
  LogFrame removal{20'000'000, {}, 0};
  removal.removed = {"cube_2"};
  LogObject cone_as_cube = cone_1;
  cone_as_cube.type = "cube";
  LogFrame comes_back{30'000'000, {cone_as_cube}, 0};
  comes_back.removed = {"cone_1", "pyramid_9", ""};
  std::vector<std::pair<std::string, std::vector<LogFrame>>> seeds = {
      {"table", {LogFrame{0, {gripper, cube_1, cube_2, cone_1}, 0}}},
      {"stack_and_hold",
       {LogFrame{0, {gripper, cube_1, cube_2, cone_1}, 0}, LogFrame{10'000'000, {grasping, held}, 0},
        LogFrame{20'000'000, {on_top}, 0}, LogFrame{30'000'000, {tilted}, 0}}},
      // Unix epoch stamps, to the nanosecond, and one before 1970.
      {"epoch_stamps",
       {LogFrame{1'700'000'000'123'456'789, {gripper, cube_1, cube_2, cone_1}, 0},
        LogFrame{1'700'000'000'133'456'789, {grasping, held}, 0}, LogFrame{-1'500'000'000, {on_top}, 0}}},
      {"bad_values", {LogFrame{0, {cube_1, bad_nan, bad_q, unknown}, 0}}},
      {"bad_names", {LogFrame{0, {cube_1, long_id, bad_utf8, control, bad_type}, 0}}},
      {"removals", {LogFrame{0, {gripper, cube_1, cube_2, cone_1}, 0}, LogFrame{10'000'000, {cube_1}, 0}, removal,
        comes_back}},
  };
  LogFrame many{0, {}, 0};
  for (int i = 0; i < 300; ++i) {  // more than the thesis cell's capacity
    LogObject o = cube_1;
    o.id = "cube_" + std::to_string(100 + i);
    o.p = {0.06 * (i % 20), 0.06 * (i / 20), 0.025};
    many.objects.push_back(o);
  }
  seeds.push_back({"over_capacity", {many}});

  const sg::fuzz::PoseArrayCdr cdr;
  int written = 0;
  for (const auto& [name, frames] : seeds) {
    for (const std::uint32_t version : {1u, 2u}) {
      std::vector<std::uint8_t> input;
      std::uint64_t sequence = 0;
      for (const LogFrame& f : frames) {
        sg::dds::PoseArrayMessage msg;
        if (const sg::Expected<sg::Ok> filled = msg.fill(kSource, ++sequence, f); !filled) {
          std::cerr << name << ": " << filled.error().message << '\n';
          return 1;
        }
        const std::vector<std::uint8_t> payload = cdr.write(msg.sample(), version);
        if (payload.empty() || payload.size() > 0xffff) {
          std::cerr << name << ": frame of " << payload.size() << " bytes does not fit a seed; skipped\n";
          continue;
        }
        // Read back as the target will: the seed must decode to the frame.
        std::vector<std::uint8_t> again = payload;
        sg_msgs_msg_dds__PoseArray_ back{};
        const bool ok = cdr.read(again, false, version, back);
        bool same = ok && sg::dds::text_of(back.source_) == kSource && back.sequence_number_ == sequence;
        if (same) {
          const LogFrame read = sg::dds::to_frame(back);
          same = read.t_ns == f.t_ns && read.objects.size() == f.objects.size() && read.removed == f.removed;
          for (std::size_t i = 0; same && i < f.objects.size(); ++i) same = read.objects[i].id == f.objects[i].id;
        }
        sg::fuzz::PoseArrayCdr::free_sample(back);
        if (!same) {
          std::cerr << name << ": a frame does not read back as written (XCDR" << version << ")\n";
          return 1;
        }
        const std::vector<std::uint8_t> one = framed(payload, version == 2 ? 2 : 0);
        input.insert(input.end(), one.begin(), one.end());
      }
      const auto file = dir / (name + "_xcdr" + std::to_string(version) + ".bin");
      std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(input.data()),
                                                  static_cast<std::streamsize>(input.size()));
      ++written;
    }
  }
  std::cout << "wrote " << written << " seeds to " << dir << '\n';
  return 0;
}
