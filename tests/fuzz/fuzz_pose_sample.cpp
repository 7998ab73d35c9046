// libFuzzer target: sgd's input path for a cell's rt/sg/<cell>/poses, from
// the bytes on the wire to the engine. An input is one or more CDR payloads, each preceded by
// a byte of encoding (bit 0: byte-swapped, bit 1: XCDR2) and a 16-bit
// length; each goes
//   Cyclone's validation and byte-swapping (dds_stream_normalize) ->
//   its reader (dds_stream_read_sample) -> dds::to_frame ->
//   io::CellInputCheck (what sgd refuses, in words) -> step(), the frame's
//   removals (any ids, as received) with its accepted objects,
// on one SceneState of the thesis cell, cycle after cycle, as sgd runs them.
// Properties beyond "no crash, no undefined behaviour": a sample the check
// accepts passes the engine's own validate_sample; the engine never keeps
// more objects than its capacity nor more triplets than its pool; every
// triplet names objects the state holds; an id the frame removes and does
// not pose again is gone after the step; a stamp in normal form (nanosec
// below 1e9) converts to nanoseconds and back to itself.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "cdr_type.hpp"
#include "sg/io/cell_input.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/cell_model.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

struct Cell {
  std::optional<sg::CellModel> model;
};

Cell& cell() {
  static Cell c;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Without the cell there is nothing to fuzz: say why, and stop.
  sg::Expected<sg::CellConfig> config = sg::load_cell_config(SG_FUZZ_CELL_CONFIG);
  if (!config) {
    std::fprintf(stderr, "fuzz_pose_sample: %s\n", config.error().message.c_str());
    std::abort();
  }
  const std::filesystem::path plugins[] = {SG_FUZZ_PLUGIN_DIR};
  sg::Expected<sg::CellModel> model = sg::CellModel::build(*config, plugins);
  if (!model) {
    std::fprintf(stderr, "fuzz_pose_sample: %s\n", model.error().message.c_str());
    std::abort();
  }
  cell().model.emplace(std::move(model.value()));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sg::fuzz::PoseArrayCdr cdr;
  const sg::CellModel& model = *cell().model;
  sg::SceneState state(model);
  sg::io::CellInputCheck input(model);
  std::vector<sg::PoseSample> samples;
  std::vector<std::string_view> removed;
  std::size_t at = 0;
  while (at + 3 <= size) {
    const std::uint8_t encoding = data[at];
    const std::size_t length = std::min<std::size_t>(size - at - 3, data[at + 1] | (data[at + 2] << 8));
    std::vector<std::uint8_t> bytes(data + at + 3, data + at + 3 + length);
    at += 3 + length;
    sg_msgs_msg_dds__PoseArray_ msg{};
    const bool ok = cdr.read(bytes, (encoding & 1) != 0, (encoding & 2) ? 2u : 1u, msg);
    if (ok) {
      const sg::io::LogFrame frame = sg::dds::to_frame(msg);
      const builtin_interfaces_msg_dds__Time_& stamp = msg.header_.stamp_;
      if (stamp.nanosec_ < 1'000'000'000) {
        builtin_interfaces_msg_dds__Time_ back{};
        check(sg::dds::to_stamp(frame.t_ns, back) && back.sec_ == stamp.sec_ && back.nanosec_ == stamp.nanosec_);
      }
      // Removals first, as the engine takes them: a removed id may come
      // back in the same frame, of any type.
      removed.assign(frame.removed.begin(), frame.removed.end());
      for (const std::string_view id : removed) input.left(id);
      samples.clear();
      for (const sg::io::LogObject& o : frame.objects) {
        if (!input.refusal(o).empty()) continue;
        samples.push_back(sg::PoseSample{o.id, o.type, o.p, o.q, o.closed});
        check(sg::validate_sample(samples.back()) == sg::SampleError::kOk);
      }
      const sg::StepResult r = sg::step(state, sg::PoseFrame{frame.t_ns, samples, removed});
      check(state.object_count() <= model.config().max_objects);
      check(state.triplets().size() <= state.triplets().capacity());
      for (const sg::Triplet& t : r.added) {
        check(state.live(t.subject) && state.live(t.object));
      }
      for (const std::string_view id : removed) {
        const bool posed =
            std::any_of(samples.begin(), samples.end(), [&](const sg::PoseSample& p) { return p.id == id; });
        check(posed || !state.find_object(id).has_value());
      }
    }
    sg::fuzz::PoseArrayCdr::free_sample(msg);
  }
  return 0;
}
