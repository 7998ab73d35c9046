// sg-perf's command line. Not real-time code.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <variant>

#include "sg/rt/realtime.hpp"
#include "sg/scene_state.hpp"

namespace sg::perf {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the run failed (RT set-up refused, cell not built, ...)
inline constexpr int kExitBadInput = 2;  // bad arguments

enum class OutputFormat { kJson, kText };
enum class FrameContent { kFull, kDelta };  // every object each cycle, or only the ones that moved
enum class SweepKind { kNone, kObjects, kMoving };

// The synthetic cell (see synthetic_cell.hpp).
struct SceneOptions {
  std::uint32_t objects = 30;        // cubes and cones, grippers not counted
  double moving_fraction = 0.1;      // of the objects, changed each cycle
  double cone_fraction = 0.25;       // the rest are cubes
  std::uint32_t objects_per_gripper = 50;
  double spacing_m = 0.15;           // grid pitch: unrelated objects are never near
  double nudge_m = 0.002;            // a nudge: past the cell's 1 mm change threshold
  double noise_pos_m = 0;            // Gaussian, every object, every cycle (std dev)
  double noise_rot_rad = 0;
  double close_to_m = 0;             // 0: close_to disabled, as in the thesis cell
  bool immediate = false;            // the thesis cell without its declared noise and dwell
  std::uint64_t seed = 1;
  FrameContent frame = FrameContent::kFull;
};

struct RunOptions {
  SceneOptions scene;
  EvaluationMode mode = EvaluationMode::kIncremental;
  std::uint32_t cycles = 2000;
  std::uint32_t warmup = 100;
  std::uint32_t period_us = 1000;
  bool load = false;
  rt::RealtimeRequest realtime{rt::Policy::kTry, 80, 1, true};
  OutputFormat format = OutputFormat::kJson;
  std::optional<std::filesystem::path> samples_file;  // per-cycle compute and wake-up, TSV
  bool print_graph = false;                           // the final graph on stderr
};

struct Options {
  RunOptions run;
  SweepKind sweep = SweepKind::kNone;
  std::filesystem::path out_dir = "sg-perf-sweep";
  double sweep_budget_s = 8;          // wall time aimed at per sweep run
  double naive_cut_s = 2;             // naive runs whose cycle would exceed this are cut
  std::set<std::string, std::less<>> given;  // the options on the command line ("--objects")
  [[nodiscard]] bool was_given(std::string_view flag) const { return given.contains(flag); }
};

// Options from argv (CLI11, sg/io/command_line.hpp); an exit code instead
// when sg-perf must stop here: 0 after --help, 2 after a bad argument
// (reported on stderr, naming the option).
std::variant<Options, int> parse_options(int argc, const char* const* argv);

const char* to_string(EvaluationMode mode) noexcept;
const char* to_string(rt::Policy policy) noexcept;

}  // namespace sg::perf
