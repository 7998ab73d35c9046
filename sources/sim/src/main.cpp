// sg-sim: plays a scripted scenario and writes a pose log (docs/SEMANTICS.md
// "Pose log", "Commands"), or
// publishes it over DDS at real pace (--publish, rt/sg/poses).
// Exit status: 0 success; 1 the output could not be written (or DDS failed);
// 2 a bad command line, scenario, cell or DDS config (the message names the
// file and line).

#include <algorithm>
#include <chrono>
#include <memory>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/cell_config.hpp"
#include "sg/sim/mujoco_backend.hpp"
#include "sg/sim/player.hpp"
#include "sg/sim/scenario.hpp"
#include "sg/suggest.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitOutput = 1;
constexpr int kExitBadInput = 2;

constexpr std::string_view kUsage =
    "usage: sg-sim --scenario FILE.toml --out LOG.jsonl [options]\n"
    "       sg-sim --scenario FILE.toml --publish [--cell NAME] [--speed X] [--dds-config FILE.xml] [options]\n"
    "\n"
    "Plays a scripted pick-and-place scenario (docs/SCENARIOS.md) and writes its\n"
    "pose log (JSON Lines, one frame a line), or publishes it over DDS as a live\n"
    "pose source would (docs/DDS.md).\n"
    "\n"
    "  --scenario FILE   the scenario (TOML)\n"
    "  --out LOG         the pose log to write; '-' for standard output\n"
    "  --publish         instead of --out: publish the frames on rt/sg/poses at\n"
    "                    real pace (frame k at start + k / (rate * speed), steady\n"
    "                    clock, absolute deadlines), one sample per frame with an\n"
    "                    increasing sequence number and stamp = the frame's t;\n"
    "                    first wait up to 10 s for a subscriber (sgd, sg record),\n"
    "                    exit after the last frame once it is acknowledged\n"
    "  --cell NAME       with --publish: the cell key of the samples\n"
    "                    (default: thesis_cell)\n"
    "  --speed X         with --publish: play X times faster than real time\n"
    "                    (default: 1)\n"
    "  --dds-config XML  with --publish: a Cyclone DDS config (e.g.\n"
    "                    config/dds/loopback.xml); default: CYCLONEDDS_URI or\n"
    "                    Cyclone's own defaults\n"
    "  --backend NAME    kinematic (default): scripted motion, a grasped object\n"
    "                    follows the gripper rigidly, a released one drops onto\n"
    "                    what is below it; mujoco: the same scenario under\n"
    "                    MuJoCo physics (gravity, contact, a two-finger gripper\n"
    "                    that holds by friction; docs/SCENARIOS.md, \"MuJoCo\n"
    "                    backend\"). A scenario with [mujoco] physics_only = true\n"
    "                    plays only on mujoco\n"
    "  --config CELL     the cell config; default: the scenario's `cell`\n"
    "                    (itself by default ../thesis_cell.toml next to the scenario)\n"
    "  --rate-hz R       frames per second (default: the scenario's rate_hz, else 100);\n"
    "                    frame k is at t = k / R from 0, to the nearest nanosecond\n"
    "  --noise-pos M     Gaussian position noise, sigma in metres per axis\n"
    "  --noise-rot RAD   Gaussian rotation noise, sigma in radians per axis of a\n"
    "                    rotation vector\n"
    "  --outliers R      per object, R samples a second off by --outlier-m in a\n"
    "                    random direction (a pose estimator's blunders)\n"
    "  --outlier-m M     the size of an outlier's jump in metres (default 0.05)\n"
    "  --dropout F       per object and frame, the chance F in [0, 1) that the\n"
    "                    object is missing from the frame (it keeps its last pose)\n"
    "  --seed N          seed of the noise (std::mt19937_64); same seed, same log\n"
    "  --timeline        print each labelled step as 'START END LABEL' (seconds) on\n"
    "                    standard output; with it, --out and --publish may be\n"
    "                    left out\n"
    "  -h, --help        this text\n"
    "\n"
    "Command-line values override the scenario's. Exit status: 0 success (also\n"
    "when --publish is stopped by SIGINT or SIGTERM), 1 the log could not be\n"
    "written or DDS failed, 2 a bad command line, scenario, cell or DDS config.\n";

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
  bool help = false;
  bool timeline = false;
  bool publish = false;
  std::optional<std::string> cell;
  std::optional<double> speed;
  std::optional<std::filesystem::path> dds_config;
  std::string backend = "kinematic";
};

const std::vector<std::string_view> kBackends = {"kinematic", "mujoco"};

std::string plural(std::size_t n, std::string_view word) {
  return std::to_string(n) + " " + std::string(word) + (n == 1 ? "" : "s");
}

int usage_error(const std::string& message) {
  std::cerr << "sg-sim: " << message << "\n(see sg-sim --help)\n";
  return kExitBadInput;
}

std::optional<double> parse_double(std::string_view text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// Returns the exit code to stop with, or nullopt to go on.
std::optional<int> parse_options(int argc, char** argv, Options& o) {
  const std::vector<std::string_view> known = {"--scenario",  "--out",   "--config",    "--rate-hz",  "--noise-pos",
                                               "--noise-rot", "--outliers", "--outlier-m", "--dropout", "--seed",  "--help",      "--timeline", "--publish",
                                               "--cell",      "--speed", "--dds-config", "--backend"};
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      o.help = true;
      continue;
    }
    if (arg == "--timeline") {
      o.timeline = true;
      continue;
    }
    if (arg == "--publish") {
      o.publish = true;
      continue;
    }
    std::string_view value;
    bool has_value = false;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    if (std::find(known.begin(), known.end(), arg) == known.end()) {
      std::string m = "unknown option '" + std::string(arg) + "'";
      const std::string near = sg::nearest_name(arg, known);
      if (!near.empty()) m += "; did you mean '" + near + "'?";
      return usage_error(m);
    }
    if (!has_value) {
      if (i + 1 >= argc) return usage_error(std::string(arg) + " needs a value");
      value = argv[++i];
    }
    const std::string name(arg);
    if (arg == "--scenario") {
      o.scenario = std::string(value);
    } else if (arg == "--out") {
      o.out = std::string(value);
    } else if (arg == "--backend") {
      if (std::find(kBackends.begin(), kBackends.end(), value) == kBackends.end()) {
        std::string m = "unknown backend '" + std::string(value) + "'";
        const std::string near = sg::nearest_name(value, kBackends);
        if (!near.empty()) m += "; did you mean '" + near + "'?";
        return usage_error(m + " (expected one of: kinematic, mujoco)");
      }
      o.backend = std::string(value);
    } else if (arg == "--config") {
      o.config = std::filesystem::path(std::string(value));
    } else if (arg == "--cell") {
      if (const std::string why = sg::tools::check_cell_name(value); !why.empty()) return usage_error(why);
      o.cell = std::string(value);
    } else if (arg == "--dds-config") {
      if (const std::string why = sg::tools::check_dds_config(std::string(value)); !why.empty()) {
        return usage_error(why);
      }
      o.dds_config = std::filesystem::path(std::string(value));
    } else if (arg == "--seed") {
      std::uint64_t seed = 0;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), seed);
      if (ec != std::errc() || end != value.data() + value.size()) {
        return usage_error("--seed " + std::string(value) + ": expected an integer >= 0");
      }
      o.seed = seed;
    } else {
      const std::optional<double> v = parse_double(value);
      if (arg == "--rate-hz") {
        if (!v || *v <= 0)
          return usage_error("--rate-hz " + std::string(value) + ": expected a rate > 0 (Hz)");
        o.rate_hz = v;
      } else if (arg == "--speed") {
        if (!v || *v <= 0)
          return usage_error("--speed " + std::string(value) + ": expected a factor > 0 (1: real time)");
        o.speed = v;
      } else if (arg == "--noise-pos") {
        if (!v || *v < 0)
          return usage_error("--noise-pos " + std::string(value) + ": expected a sigma >= 0 (metres)");
        o.noise_pos = v;
      } else if (arg == "--outliers") {
        if (!v || *v < 0) return usage_error("--outliers " + std::string(value) + ": expected a rate >= 0 (per second)");
        o.outliers_per_s = v;
      } else if (arg == "--outlier-m") {
        if (!v || *v < 0) return usage_error("--outlier-m " + std::string(value) + ": expected a distance >= 0 (metres)");
        o.outlier_m = v;
      } else if (arg == "--dropout") {
        if (!v || *v < 0 || *v >= 1) return usage_error("--dropout " + std::string(value) + ": expected a fraction in [0, 1)");
        o.dropout = v;
      } else if (arg == "--noise-rot") {
        if (!v || *v < 0)
          return usage_error("--noise-rot " + std::string(value) + ": expected a sigma >= 0 (radians)");
        o.noise_rot = v;
      }
    }
  }
  if (o.help) return std::nullopt;
  if (o.scenario.empty()) return usage_error("--scenario FILE.toml is required");
  if (!o.out.empty() && o.publish) {
    return usage_error("--out and --publish exclude each other: write a log or publish it, not both");
  }
  if (o.out.empty() && !o.publish && !o.timeline) return usage_error("--out LOG.jsonl or --publish is required");
  if (!o.publish) {
    for (const auto& [given, flag] :
         {std::pair{o.cell.has_value(), "--cell"}, std::pair{o.speed.has_value(), "--speed"},
          std::pair{o.dds_config.has_value(), "--dds-config"}}) {
      if (given) return usage_error(std::string(flag) + " applies only with --publish");
    }
  }
  return std::nullopt;
}

// --publish: the frames over DDS at real pace (or `speed` times faster).
int publish(sg::sim::FrameSource& player, const Options& options) {
  sg::tools::install_stop_handlers();
  sg::tools::PosePublisherOptions popt;
  popt.tool = "sg-sim";
  popt.cell = options.cell.value_or(sg::dds::kDefaultCell);
  popt.speed = options.speed.value_or(1.0);
  popt.dds_config = options.dds_config;
  sg::Expected<sg::tools::PosePublisher> publisher = sg::tools::PosePublisher::create(popt);
  if (!publisher) {
    std::cerr << "sg-sim: " << publisher.error().message << '\n';
    return options.dds_config ? kExitBadInput : kExitOutput;
  }
  publisher->wait_for_readers();

  sg::io::LogFrame frame;
  bool stopped = false;
  while (!player.done()) {
    if (!player.next_frame(frame)) {
      publisher->finish();
      std::cerr << "sg-sim: " << player.error() << '\n';
      return kExitOutput;
    }
    const sg::tools::PosePublisher::Sent sent = publisher->publish(frame);
    if (sent == sg::tools::PosePublisher::Sent::kStopped) {
      stopped = true;
      break;
    }
    if (sent == sg::tools::PosePublisher::Sent::kFailed) {
      std::cerr << "sg-sim: " << publisher->error() << '\n';
      return kExitOutput;
    }
  }
  publisher->finish();

  for (const std::string& note : player.notes()) std::cerr << "sg-sim: note: " << note << '\n';
  const sg::sim::Scenario& sc = player.scenario();
  std::cerr << "sg-sim: " << sc.name << ": published " << publisher->frames_sent() << " of " << player.frame_count()
            << " frames, 0 to " << player.end_time() << " s at " << sc.rate_hz << " Hz, speed " << popt.speed
            << ", in " << std::fixed << std::setprecision(3) << publisher->elapsed_s() << " s (latest frame "
            << publisher->worst_lateness_s() * 1000 << " ms after its time) on " << sg::dds::kPosesTopic
            << " as cell " << popt.cell << ", " << publisher->matched_readers() << " subscribers (first matched after "
            << publisher->discovery_s() * 1000 << " ms)" << (stopped ? " (stopped by signal)" : "") << '\n';
  return kExitOk;
}

}  // namespace

static int run_tool(int argc, char** argv) {
  Options options;
  if (const std::optional<int> stop = parse_options(argc, argv, options)) return *stop;
  if (options.help) {
    std::cout << kUsage;
    return kExitOk;
  }

  sg::Expected<sg::sim::Scenario> scenario = sg::sim::load_scenario(options.scenario);
  if (!scenario) {
    std::cerr << scenario.error().message << '\n';
    return kExitBadInput;
  }
  if (options.rate_hz) scenario->rate_hz = *options.rate_hz;
  if (options.noise_pos) scenario->noise_pos = *options.noise_pos;
  if (options.noise_rot) scenario->noise_rot = *options.noise_rot;
  if (options.outliers_per_s) scenario->outliers_per_s = *options.outliers_per_s;
  if (options.outlier_m) scenario->outlier_m = *options.outlier_m;
  if (options.dropout) scenario->dropout = *options.dropout;
  if (options.seed) scenario->seed = *options.seed;
  if (options.config) {
    scenario->cell = *options.config;
    scenario->cell_line = 0;
  }

  const sg::Expected<sg::CellConfig> cell = sg::load_cell_config(scenario->cell);
  if (!cell) {
    std::cerr << cell.error().message << '\n';
    if (scenario->cell_line != 0) {
      std::cerr << options.scenario.string() << ':' << scenario->cell_line
                << ": the cell config named here\n";
    } else if (!options.config) {
      std::cerr << options.scenario.string() << ": (the default cell " << sg::sim::kDefaultCell
                << "; name another with `cell` in [scenario] or --config)\n";
    }
    return kExitBadInput;
  }

  const bool mujoco = options.backend == "mujoco";
  if (!mujoco && scenario->mujoco.physics_only) {
    std::cerr << options.scenario.string() << ':' << scenario->mujoco.physics_only_line
              << ": this scenario is physics-only ([mujoco] physics_only = true): the kinematic backend cannot "
                 "play what happens in it; expected --backend mujoco\n";
    return kExitBadInput;
  }
  sg::Expected<sg::sim::Plan> plan =
      sg::sim::Plan::create(std::move(scenario.value()), sg::sim::type_geometry_of(cell.value()));
  if (!plan) {
    std::cerr << plan.error().message << '\n';
    return kExitBadInput;
  }
  std::unique_ptr<sg::sim::FrameSource> player;
  if (mujoco) {
    sg::Expected<sg::sim::MujocoPlayer> physics = sg::sim::MujocoPlayer::create(std::move(plan.value()));
    if (!physics) {
      std::cerr << physics.error().message << '\n';
      return kExitBadInput;
    }
    player = std::make_unique<sg::sim::MujocoPlayer>(std::move(physics.value()));
  } else {
    player = std::make_unique<sg::sim::Player>(sg::sim::Player::create(std::move(plan.value())));
  }

  if (options.timeline) {
    std::cout << std::fixed << std::setprecision(3);
    for (const sg::sim::StepTime& st : player->timeline()) {
      if (!st.label.empty()) std::cout << st.start << ' ' << st.end << ' ' << st.label << '\n';
    }
    if (options.out.empty() && !options.publish) return kExitOk;
  }
  if (options.publish) return publish(*player, options);

  const bool to_stdout = options.out == "-";
  std::ofstream file;
  if (!to_stdout) {
    file.open(options.out, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "sg-sim: cannot open " << options.out.string() << " for writing ("
                << std::generic_category().message(errno) << ")\n";
      return kExitOutput;
    }
  }
  std::ostream& out = to_stdout ? std::cout : file;

  const auto started = std::chrono::steady_clock::now();
  sg::io::LogFrame frame;
  while (!player->done() && out) {
    if (!player->next_frame(frame)) {
      out.flush();
      std::cerr << "sg-sim: " << player->error() << "\nsg-sim: stopped after " << player->frames_played() - 1
                << " frames written\n";
      return kExitOutput;
    }
    out << sg::io::format_frame_line(frame) << '\n';
  }
  out.flush();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!out) {
    std::cerr << "sg-sim: writing " << (to_stdout ? std::string("standard output") : options.out.string())
              << " failed after " << player->frames_played() << " frames (" << std::generic_category().message(errno)
              << ")\n";
    return kExitOutput;
  }

  for (const std::string& note : player->notes()) std::cerr << "sg-sim: note: " << note << '\n';
  const sg::sim::Scenario& sc = player->scenario();
  std::cerr << "sg-sim: " << sc.name << ": " << player->frames_played() << " frames, 0 to "
            << player->end_time() << " s at " << sc.rate_hz << " Hz, " << plural(sc.objects.size(), "object")
            << ", " << plural(sc.steps.size(), "step") << ", noise " << sc.noise_pos << " m / "
            << sc.noise_rot << " rad (seed " << sc.seed << "), backend " << options.backend;
  if (mujoco) {
    const auto& physics = static_cast<const sg::sim::MujocoPlayer&>(*player);
    std::cerr << " (" << physics.steps_per_frame() << " steps of " << physics.timestep() * 1000 << " ms a frame)";
  }
  std::cerr << ", in " << std::fixed << std::setprecision(3) << elapsed << " s -> "
            << (to_stdout ? std::string("stdout") : options.out.string()) << '\n';
  return kExitOk;
}

int main(int argc, char** argv) { return sg::cli::guarded_main("sg-sim", run_tool, argc, argv); }
