// sg-sim: plays a scripted scenario and writes a pose log (docs/SEMANTICS.md
// "Pose log", "Commands"), or
// publishes it over DDS at real pace (--publish, rt/sg/<cell>/poses).
// Exit status: 0 success; 1 the output could not be written (or DDS failed);
// 2 a bad command line, scenario, cell or DDS config (the message names the
// file and line).

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <variant>
#include <vector>

#include "sg/cell_config.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/number_text.hpp"
#include "sg/sim/mujoco_backend.hpp"
#include "sg/sim/player.hpp"
#include "sg/sim/scenario.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitOutput = 1;
constexpr int kExitBadInput = 2;

constexpr const char* kDescription =
    R"(Plays a scripted pick-and-place scenario (docs/SCENARIOS.md) and writes its
pose log (JSON Lines, one frame a line) with --out, or publishes it over DDS
as a live pose source would with --publish (docs/DDS.md); a summary of the run
on stderr. Command-line values override the scenario's.
Exit status: 0 success (also when --publish is stopped by SIGINT or SIGTERM),
1 the log could not be written or DDS failed, 2 a bad command line, scenario,
cell or DDS config.)";

struct Options {
  std::filesystem::path scenario;
  std::filesystem::path out;
  std::optional<std::filesystem::path> config;
  std::optional<double> rate_hz;
  std::optional<double> noise_pos;
  std::optional<double> noise_rot;
  std::optional<double> outliers_per_s;
  std::optional<double> outlier_m;
  std::optional<double> dropout;
  std::optional<std::uint64_t> seed;
  bool timeline = false;
  bool publish = false;
  std::string cell = sg::dds::kDefaultCell;
  std::string source;  // empty: sg_sim
  double speed = 1.0;
  std::optional<std::filesystem::path> dds_config;
  std::string backend = "kinematic";
};

std::string plural(std::size_t n, std::string_view word) {
  return std::to_string(n) + " " + std::string(word) + (n == 1 ? "" : "s");
}

// --out, --publish and the options that go only with --publish.
void add_output_options(CLI::App& app, Options& o) {
  CLI::Option* out = app.add_option("--out", o.out, "the pose log to write; '-' for standard output")
                         ->option_text("LOG.jsonl");
  CLI::Option* publish = app.add_flag(
      "--publish", o.publish,
      "instead of --out: publish the frames on rt/sg/<cell>/poses at real pace\n"
      "(frame k at start + k / (rate * speed), steady clock, absolute deadlines),\n"
      "one sample per frame as source sg_sim, with an increasing sequence number\n"
      "and stamp = the frame's t; first wait up to 10 s for a subscriber (sgd,\n"
      "sg record), exit after the last frame once it is acknowledged");
  out->excludes(publish);
  sg::tools::add_cell_option(app, o.cell)
      ->description("with --publish: the cell whose poses topic it writes (default: thesis_cell)")
      ->needs(publish);
  sg::tools::add_source_option(app, o.source, "sg_sim")
      ->description("with --publish: the source's name in every frame (default: sg_sim);\n"
                    "two sources of one cell need two names")
      ->needs(publish);
  app.add_option("--speed", o.speed, "with --publish: play X times faster than real time (default: 1)")
      ->option_text("X")
      ->check(sg::cli::positive_number())
      ->needs(publish);
  sg::tools::add_dds_config_option(app, o.dds_config)
      ->description("with --publish: a Cyclone DDS config (e.g. config/dds/loopback.xml);\n"
                    "default: CYCLONEDDS_URI or Cyclone's own defaults")
      ->needs(publish);
  app.add_flag("--timeline", o.timeline,
               "print each labelled step as 'START END LABEL' (seconds) on standard\n"
               "output; with it, --out and --publish may be left out");
}

// What is played: the scenario, its backend, cell and rate.
void add_play_options(CLI::App& app, Options& o) {
  app.add_option("--scenario", o.scenario, "the scenario (TOML); required")->option_text("FILE.toml")->required();
  app.add_option("--backend", o.backend,
                 "kinematic (default): scripted motion, a grasped object follows the gripper\n"
                 "rigidly, a released one drops onto what is below it; mujoco: the same\n"
                 "scenario under MuJoCo physics (gravity, contact, a two-finger gripper that\n"
                 "holds by friction; docs/SCENARIOS.md, \"MuJoCo backend\"). A scenario with\n"
                 "[mujoco] physics_only = true plays only on mujoco")
      ->option_text("kinematic|mujoco")
      ->check(sg::cli::one_of({"kinematic", "mujoco"}));
  app.add_option("--config", o.config,
                 "the cell config; default: the scenario's `cell` (itself by default\n"
                 "../thesis_cell.toml next to the scenario)")
      ->option_text("CELL.toml");
  app.add_option("--rate-hz", o.rate_hz,
                 "frames per second (default: the scenario's rate_hz, else 100);\n"
                 "frame k is at t = k / R from 0, to the nearest nanosecond")
      ->option_text("R")
      ->check(sg::cli::positive_number());
}

// The pose estimator's errors, simulated.
void add_noise_options(CLI::App& app, Options& o) {
  app.add_option("--noise-pos", o.noise_pos, "Gaussian position noise, sigma in metres per axis")
      ->option_text("M")
      ->check(sg::cli::non_negative());
  app.add_option("--noise-rot", o.noise_rot, "Gaussian rotation noise, sigma in radians per axis of a rotation vector")
      ->option_text("RAD")
      ->check(sg::cli::non_negative());
  app.add_option("--outliers", o.outliers_per_s,
                 "per object, R samples a second off by --outlier-m in a random direction\n"
                 "(a pose estimator's blunders)")
      ->option_text("R")
      ->check(sg::cli::non_negative());
  app.add_option("--outlier-m", o.outlier_m, "the size of an outlier's jump in metres (default 0.05)")
      ->option_text("M")
      ->check(sg::cli::non_negative());
  app.add_option("--dropout", o.dropout,
                 "per object and frame, the chance F in [0, 1) that the object is missing\n"
                 "from the frame (it keeps its last pose)")
      ->option_text("F")
      ->check(sg::cli::number_in_half_open(0, 1));
  app.add_option_function<std::string>(
         "--seed", [&o](const std::string& v) { o.seed = sg::cli::parse_count(v); },
         "seed of the noise (std::mt19937_64); same seed, same log")
      ->check(sg::cli::count_in(0, UINT64_MAX))
      ->option_text("N");
}

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  sg::cli::CommandLine line("sg-sim", kDescription);
  CLI::App& app = line.app();
  add_play_options(app, o);
  add_output_options(app, o);
  add_noise_options(app, o);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (o.out.empty() && !o.publish && !o.timeline) return line.usage_error("--out LOG.jsonl or --publish is required");
  return o;
}

// The scenario with the command line's overrides, or nullopt (reported).
std::optional<sg::sim::Scenario> load_scenario(const Options& o) {
  sg::Expected<sg::sim::Scenario> scenario = sg::sim::load_scenario(o.scenario);
  if (!scenario) {
    std::cerr << scenario.error().message << '\n';
    return std::nullopt;
  }
  sg::sim::Scenario sc = std::move(scenario.value());
  if (o.rate_hz) sc.rate_hz = *o.rate_hz;
  if (o.noise_pos) sc.noise_pos = *o.noise_pos;
  if (o.noise_rot) sc.noise_rot = *o.noise_rot;
  if (o.outliers_per_s) sc.outliers_per_s = *o.outliers_per_s;
  if (o.outlier_m) sc.outlier_m = *o.outlier_m;
  if (o.dropout) sc.dropout = *o.dropout;
  if (o.seed) sc.seed = *o.seed;
  if (o.config) {
    sc.cell = *o.config;
    sc.cell_line = 0;
  }
  return sc;
}

// The scenario's cell config, or nullopt (reported, with where it was named).
std::optional<sg::CellConfig> load_cell(const Options& o, const sg::sim::Scenario& sc) {
  sg::Expected<sg::CellConfig> cell = sg::load_cell_config(sc.cell);
  if (cell) return std::move(cell.value());
  std::cerr << cell.error().message << '\n';
  if (sc.cell_line != 0) {
    std::cerr << o.scenario.string() << ':' << sc.cell_line << ": the cell config named here\n";
  } else if (!o.config) {
    std::cerr << o.scenario.string() << ": (the default cell " << sg::sim::kDefaultCell
              << "; name another with `cell` in [scenario] or --config)\n";
  }
  return std::nullopt;
}

// The player of the scenario on the chosen backend, or nullptr (reported).
std::unique_ptr<sg::sim::FrameSource> make_player(const Options& o) {
  std::optional<sg::sim::Scenario> scenario = load_scenario(o);
  if (!scenario) return nullptr;
  const std::optional<sg::CellConfig> cell = load_cell(o, *scenario);
  if (!cell) return nullptr;
  const bool mujoco = o.backend == "mujoco";
  if (!mujoco && scenario->mujoco.physics_only) {
    std::cerr << o.scenario.string() << ':' << scenario->mujoco.physics_only_line
              << ": this scenario is physics-only ([mujoco] physics_only = true): the kinematic backend cannot "
                 "play what happens in it; expected --backend mujoco\n";
    return nullptr;
  }
  sg::Expected<sg::sim::Plan> plan = sg::sim::Plan::create(std::move(*scenario), sg::sim::type_geometry_of(*cell));
  if (!plan) {
    std::cerr << plan.error().message << '\n';
    return nullptr;
  }
  if (!mujoco) return std::make_unique<sg::sim::Player>(sg::sim::Player::create(std::move(plan.value())));
  sg::Expected<sg::sim::MujocoPlayer> physics = sg::sim::MujocoPlayer::create(std::move(plan.value()));
  if (!physics) {
    std::cerr << physics.error().message << '\n';
    return nullptr;
  }
  return std::make_unique<sg::sim::MujocoPlayer>(std::move(physics.value()));
}

void print_timeline(const sg::sim::FrameSource& player) {
  for (const sg::sim::StepTime& st : player.timeline()) {
    if (!st.label.empty()) {
      std::cout << sg::fixed_text(st.start, 3) << ' ' << sg::fixed_text(st.end, 3) << ' ' << st.label << '\n';
    }
  }
}

void print_notes(const sg::sim::FrameSource& player) {
  for (const std::string& note : player.notes()) std::cerr << "sg-sim: note: " << note << '\n';
}

// Plays every frame into the publisher at its pace; kExitOk also when a
// signal stopped it (`stopped`).
int publish_frames(sg::sim::FrameSource& player, sg::tools::PosePublisher& publisher, bool& stopped) {
  sg::io::LogFrame frame;
  while (!player.done()) {
    if (!player.next_frame(frame)) {
      publisher.finish();
      std::cerr << "sg-sim: " << player.error() << '\n';
      return kExitOutput;
    }
    const sg::tools::PosePublisher::Sent sent = publisher.publish(frame);
    if (sent == sg::tools::PosePublisher::Sent::kStopped) {
      stopped = true;
      break;
    }
    if (sent == sg::tools::PosePublisher::Sent::kFailed) {
      std::cerr << "sg-sim: " << publisher.error() << '\n';
      return kExitOutput;
    }
  }
  publisher.finish();
  return kExitOk;
}

// --publish: the frames over DDS at real pace (or --speed times faster).
int publish(sg::sim::FrameSource& player, const Options& o) {
  sg::tools::install_stop_handlers();
  sg::tools::PosePublisherOptions popt;
  popt.tool = "sg-sim";
  popt.cell = o.cell;
  popt.source = o.source;
  popt.speed = o.speed;
  popt.dds_config = o.dds_config;
  bool bad_config = false;
  sg::Expected<sg::tools::PosePublisher> publisher = sg::tools::PosePublisher::create(popt, &bad_config);
  if (!publisher) {
    std::cerr << "sg-sim: " << publisher.error().message << '\n';
    return bad_config ? kExitBadInput : kExitOutput;
  }
  publisher->wait_for_readers();
  bool stopped = false;
  if (const int exit = publish_frames(player, *publisher, stopped); exit != kExitOk) return exit;

  print_notes(player);
  const sg::sim::Scenario& sc = player.scenario();
  std::cerr << "sg-sim: " << sc.name << ": published " << publisher->frames_sent() << " of " << player.frame_count()
            << " frames, 0 to " << sg::number_text(player.end_time()) << " s at " << sg::number_text(sc.rate_hz)
            << " Hz, speed " << sg::number_text(popt.speed) << ", in " << sg::fixed_text(publisher->elapsed_s(), 3)
            << " s (latest frame " << sg::fixed_text(publisher->worst_lateness_s() * 1000, 3)
            << " ms after its time) on " << publisher->topic() << " as source " << publisher->source() << ", "
            << publisher->matched_readers() << " subscribers (first matched after "
            << sg::fixed_text(publisher->discovery_s() * 1000, 3) << " ms)" << (stopped ? " (stopped by signal)" : "")
            << '\n';
  return kExitOk;
}

// The summary of a log written: what was played, how, where to.
void print_log_summary(const sg::sim::FrameSource& player, const Options& o, double elapsed_s) {
  print_notes(player);
  const sg::sim::Scenario& sc = player.scenario();
  std::cerr << "sg-sim: " << sc.name << ": " << player.frames_played() << " frames, 0 to "
            << sg::number_text(player.end_time()) << " s at " << sg::number_text(sc.rate_hz) << " Hz, "
            << plural(sc.objects.size(), "object") << ", " << plural(sc.steps.size(), "step") << ", noise "
            << sg::number_text(sc.noise_pos) << " m / " << sg::number_text(sc.noise_rot) << " rad (seed " << sc.seed
            << "), backend " << o.backend;
  if (o.backend == "mujoco") {
    const auto& physics = static_cast<const sg::sim::MujocoPlayer&>(player);
    std::cerr << " (" << physics.steps_per_frame() << " steps of " << sg::number_text(physics.timestep() * 1000)
              << " ms a frame)";
  }
  std::cerr << ", in " << sg::fixed_text(elapsed_s, 3) << " s -> " << (o.out == "-" ? std::string("stdout") : o.out.string())
            << '\n';
}

// --out: every frame as a line of the pose log.
int write_log(sg::sim::FrameSource& player, const Options& o) {
  const bool to_stdout = o.out == "-";
  std::ofstream file;
  if (!to_stdout) {
    file.open(o.out, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "sg-sim: cannot open " << o.out.string() << " for writing ("
                << std::generic_category().message(errno) << ")\n";
      return kExitOutput;
    }
  }
  std::ostream& out = to_stdout ? std::cout : file;
  const auto started = std::chrono::steady_clock::now();
  sg::io::LogFrame frame;
  while (!player.done() && out) {
    if (!player.next_frame(frame)) {
      out.flush();
      std::cerr << "sg-sim: " << player.error() << "\nsg-sim: stopped after " << player.frames_played() - 1
                << " frames written\n";
      return kExitOutput;
    }
    out << sg::io::format_frame_line(frame) << '\n';
  }
  out.flush();
  if (!out) {
    std::cerr << "sg-sim: writing " << (to_stdout ? std::string("standard output") : o.out.string())
              << " failed after " << player.frames_played() << " frames (" << std::generic_category().message(errno)
              << ")\n";
    return kExitOutput;
  }
  print_log_summary(player, o, std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return kExitOk;
}

int run(const Options& o) {
  const std::unique_ptr<sg::sim::FrameSource> player = make_player(o);
  if (!player) return kExitBadInput;
  if (o.timeline) {
    print_timeline(*player);
    if (o.out.empty() && !o.publish) return kExitOk;
  }
  if (o.publish) return publish(*player, o);
  return write_log(*player, o);
}

int run_tool(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sg-sim", run_tool, argc, argv); }
