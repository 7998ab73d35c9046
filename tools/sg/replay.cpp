// sg replay: publishes a pose log (docs/SEMANTICS.md "Pose log") on a cell's
// rt/sg/<cell>/poses at the log's own pace, as a live source would, for sgd,
// sg record or any subscriber.

#include <algorithm>
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/dds/recording.hpp"
#include "sg/io/time_text.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Publishes a pose log (JSON Lines, docs/SEMANTICS.md "Pose log"; or the poses
of an MCAP recording of 'sg record --format mcap', docs/MCAP.md) on the
cell's rt/sg/<cell>/poses at its own pace: the frame at time t goes out
(t - t0) / X seconds after the first, on a steady clock with absolute
deadlines, one sample per frame as source sg_replay, with an increasing
sequence number, stamp = t, exactly (integer nanoseconds from the log's
text, epoch times too), and the frame's "removed" ids. Exits after the last
frame, once the subscribers acknowledged it.
Before the first frame it waits up to 10 s for a subscriber (sgd, sg record)
so that a subscriber started just before does not miss the start; without
one it warns and plays anyway. Bad frames and objects in the log are
reported on stderr with their line (in an MCAP file: the message's number
on the poses channel) and skipped, as in sg eval; so is a frame
whose t the stamp cannot hold (builtin_interfaces/Time: int32 seconds, Unix
time 1901-12-13 to 2038-01-19). Exit 0 on success (also when stopped by
SIGINT or SIGTERM), 1 when DDS fails, 2 on bad arguments or a log that
cannot be read or holds no valid frame.)";

struct Options {
  std::filesystem::path log;
  PosePublisherOptions publisher;
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  o.publisher.tool = "sg replay";
  cli::CommandLine line("sg replay", kDescription);
  CLI::App& app = line.app();
  app.add_option("LOG", o.log,
                 "the pose log (as written by sg-sim or sg record), or an\n"
                 "MCAP recording (its poses channel, in the order recorded)")->required();
  app.add_option("--speed", o.publisher.speed, "play X times faster (X > 0); default: 1, real time")
      ->option_text("X")
      ->check(cli::positive_number());
  add_cell_option(app, o.publisher.cell)->description("the cell whose poses topic it writes; default: thesis_cell");
  add_source_option(app, o.publisher.source, "sg_replay");
  add_dds_config_option(app, o.publisher.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

// The log's frames that can be published, every issue reported on stderr
// in line order (a time the stamp cannot hold is found here, so that it is
// reported with its line instead of failing the run midway). nullopt: the
// log cannot be read (reported).
std::optional<std::vector<io::LogFrame>> load_frames(const std::filesystem::path& log, std::size_t& issue_count) {
  std::vector<io::LogIssue> issues;
  std::vector<std::string> warnings;
  Expected<std::vector<io::LogFrame>> frames = dds::read_recording(log, issues, warnings);
  if (!frames) {
    std::cerr << "sg replay: " << frames.error().message << '\n';
    return std::nullopt;
  }
  for (const std::string& w : warnings) std::cerr << "sg replay: warning: " << w << '\n';
  std::erase_if(*frames, [&](const io::LogFrame& f) {
    std::string why = dds::stamp_range_problem(f.t_ns);
    if (why.empty()) return false;
    issues.push_back({f.line, std::move(why) + "; frame skipped"});
    return true;
  });
  std::sort(issues.begin(), issues.end(), [](const auto& a, const auto& b) { return a.line < b.line; });
  for (const io::LogIssue& issue : issues)
    std::cerr << log.string() << ":" << issue.line << ": " << issue.message << '\n';
  issue_count = issues.size();
  return std::move(*frames);
}

void print_summary(const Options& o, const PosePublisher& publisher, const std::vector<io::LogFrame>& frames,
                   std::size_t issues) {
  std::string s = "sg replay: " + std::to_string(publisher.frames_sent()) + " of " + std::to_string(frames.size()) +
                  " frames of " + o.log.string() + " (t " + io::fixed_seconds_text(frames.front().t_ns, 3) +
                  " to " + io::fixed_seconds_text(frames.back().t_ns, 3) + ") on " + publisher.topic() +
                  " as source " + publisher.source() +
                  " at speed " + number_text(o.publisher.speed, 3) + " in " + fixed_text(publisher.elapsed_s(), 3) +
                  " s (latest frame " + fixed_text(publisher.worst_lateness_s() * 1000, 3) + " ms after its time), " +
                  std::to_string(publisher.matched_readers()) + " subscribers (first matched after " +
                  fixed_text(publisher.discovery_s() * 1000, 3) + " ms)";
  if (issues > 0) s += ", " + std::to_string(issues) + " input issues skipped";
  if (stop_requested()) s += " (stopped by signal)";
  std::cerr << s << '\n';
}

// Reads the log and publishes it at its pace.
int run(const Options& o) {
  std::size_t issues = 0;
  const std::optional<std::vector<io::LogFrame>> frames = load_frames(o.log, issues);
  if (!frames) return cli::kExitBadInput;
  if (frames->empty()) {
    std::cerr << "sg replay: " << o.log.string() << ": no valid frame to publish\n";
    return cli::kExitBadInput;
  }
  install_stop_handlers();
  bool bad_config = false;
  Expected<PosePublisher> publisher = PosePublisher::create(o.publisher, &bad_config);
  if (!publisher) {
    std::cerr << "sg replay: " << publisher.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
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
  print_summary(o, *publisher, *frames, issues);
  return cli::kExitOk;
}

}  // namespace

int replay_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
