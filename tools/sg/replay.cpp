// sg replay: publishes a pose log (docs/SEMANTICS.md "Pose log") on rt/sg/poses at the log's own
// pace, as a live source would, for sgd, sg record or any subscriber.

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "sg/io/cli.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/time_text.hpp"
#include "sg/suggest.hpp"

namespace sg::tools {
namespace {

constexpr const char* kUsage = R"(usage: sg replay LOG.jsonl [--speed X] [--cell NAME] [--dds-config FILE.xml]

Publishes a pose log (JSON Lines, docs/SEMANTICS.md "Pose log") on rt/sg/poses at its own pace:
the frame at time t goes out (t - t0) / X seconds after the first, on a
steady clock with absolute deadlines, one sample per frame with an
increasing sequence number and stamp = t, exactly (integer nanoseconds from
the log's text, epoch times too). Exits after the last frame, once the
subscribers acknowledged it.

  LOG.jsonl           the pose log (as written by sg-sim or sg record)
  --speed X           play X times faster (X > 0); default: 1, real time
  --cell NAME         the cell key of every sample; default: thesis_cell
  --dds-config XML    a Cyclone DDS config (e.g. config/dds/loopback.xml);
                      default: CYCLONEDDS_URI or Cyclone's own defaults

Before the first frame it waits up to 10 s for a subscriber (sgd, sg record)
so that a subscriber started just before does not miss the start; without
one it warns and plays anyway. Bad frames and objects in the log are
reported on stderr with their line and skipped, as in sg eval; so is a frame
whose t the stamp cannot hold (builtin_interfaces/Time: int32 seconds, Unix
time 1901-12-13 to 2038-01-19). Exit 0 on
success (also when stopped by SIGINT or SIGTERM), 1 when DDS fails, 2 on bad
arguments or a log that cannot be read or holds no valid frame.
)";

int usage_error(const std::string& message) {
  std::cerr << "sg replay: " << message << "\n(run 'sg replay --help' for the options)\n";
  return cli::kExitBadInput;
}

}  // namespace

int replay_main(int argc, char** argv) {
  std::filesystem::path log;
  PosePublisherOptions popt;
  popt.tool = "sg replay";
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return cli::kExitOk;
    }
    if (!a.starts_with("-") || a == "-") {
      if (!log.empty()) {
        return usage_error("one pose log at a time: '" + log.string() + "' and '" + std::string(a) + "'");
      }
      log = std::string(a);
      continue;
    }
    const bool known = a == "--speed" || a == "--cell" || a == "--dds-config";
    if (!known) {
      return usage_error("unknown option '" + std::string(a) + "'" +
                         did_you_mean(a, {"--speed", "--cell", "--dds-config", "--help"}));
    }
    if (i + 1 >= argc) return usage_error(std::string(a) + " needs a value");
    const std::string_view v = argv[++i];
    if (a == "--speed") {
      const std::optional<double> speed = cli::parse_number(v);
      if (!speed || *speed <= 0) return usage_error("--speed needs a factor > 0, not '" + std::string(v) + "'");
      popt.speed = *speed;
    } else if (a == "--cell") {
      if (const std::string why = check_cell_name(v); !why.empty()) return usage_error(why);
      popt.cell = std::string(v);
    } else if (a == "--dds-config") {
      if (const std::string why = check_dds_config(std::string(v)); !why.empty()) return usage_error(why);
      popt.dds_config = std::string(v);
    }
  }
  if (log.empty()) return usage_error("the pose log to replay is required: sg replay LOG.jsonl");

  std::vector<io::LogIssue> issues;
  Expected<std::vector<io::LogFrame>> frames = io::read_pose_log(log, issues);
  if (!frames) {
    std::cerr << "sg replay: " << frames.error().message << '\n';
    return cli::kExitBadInput;
  }
  // What the stamp cannot hold is found here, so that it is reported with
  // its line instead of failing the run midway.
  std::erase_if(*frames, [&](const io::LogFrame& f) {
    std::string why = dds::stamp_range_problem(f.t_ns);
    if (why.empty()) return false;
    issues.push_back({f.line, std::move(why) + "; frame skipped"});
    return true;
  });
  std::sort(issues.begin(), issues.end(), [](const auto& a, const auto& b) { return a.line < b.line; });
  for (const io::LogIssue& issue : issues)
    std::cerr << log.string() << ":" << issue.line << ": " << issue.message << '\n';
  // The pose topic has no field for removals yet: say so rather than drop
  // them unseen.
  const auto with_removals =
      std::count_if(frames->begin(), frames->end(), [](const io::LogFrame& f) { return !f.removed.empty(); });
  if (with_removals > 0) {
    const auto first = std::find_if(frames->begin(), frames->end(), [](const io::LogFrame& f) { return !f.removed.empty(); });
    std::cerr << "sg replay: " << log.string() << ":" << first->line << ": " << with_removals
              << " frame(s) list removals (\"removed\"), which the pose topic does not carry: those objects stay "
                 "in the cell; sg eval takes them\n";
  }
  if (frames->empty()) {
    std::cerr << "sg replay: " << log.string() << ": no valid frame to publish\n";
    return cli::kExitBadInput;
  }

  install_stop_handlers();
  const bool has_config = popt.dds_config.has_value();
  Expected<PosePublisher> publisher = PosePublisher::create(popt);
  if (!publisher) {
    std::cerr << "sg replay: " << publisher.error().message << '\n';
    return has_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  publisher->wait_for_readers();

  for (const io::LogFrame& frame : *frames) {
    const PosePublisher::Sent sent = publisher->publish(frame);
    if (sent == PosePublisher::Sent::kStopped) break;
    if (sent == PosePublisher::Sent::kFailed) {
      std::cerr << "sg replay: " << publisher->error() << '\n';
      return cli::kExitFailure;
    }
  }
  publisher->finish();

  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << "sg replay: " << publisher->frames_sent() << " of " << frames->size()
    << " frames of " << log.string() << " (t " << io::fixed_seconds_text(frames->front().t_ns, 3) << " to "
    << io::fixed_seconds_text(frames->back().t_ns, 3) << ") as cell "
    << popt.cell << " at speed " << std::defaultfloat << popt.speed << std::fixed << " in " << publisher->elapsed_s()
    << " s (latest frame " << publisher->worst_lateness_s() * 1000 << " ms after its time), "
    << publisher->matched_readers() << " subscribers (first matched after " << publisher->discovery_s() * 1000
    << " ms)";
  if (!issues.empty()) s << ", " << issues.size() << " input issues skipped";
  if (stop_requested()) s << " (stopped by signal)";
  std::cerr << s.str() << '\n';
  return cli::kExitOk;
}

}  // namespace sg::tools
