// sg record: writes the live pose stream of a cell (rt/sg/poses) as a pose
// log (docs/SEMANTICS.md "Pose log"), one line per sample, flushed as it comes, so that the log is
// whole up to the last frame however the recorder ends.

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <unordered_set>
#include <variant>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/time_text.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Subscribes to the pose stream rt/sg/poses and writes every frame of one cell
as a pose log (JSON Lines, docs/SEMANTICS.md "Pose log"; t = the sample's
stamp, written exactly to the nanosecond, epoch times too), one line per
frame, flushed at once. Ends on SIGINT or SIGTERM, or with --timeout; prints
a summary on stderr. Play the log back with 'sg replay', evaluate it with
'sg eval'.
The reader keeps every sample (keep-all history), so a recorder misses no
frame a reliable source sent; gaps in a source's sequence numbers are
counted in the summary. Exit 0 when the recording ended normally, 1 on a
DDS or write failure, 2 on bad arguments or an output that cannot be opened.)";

struct Options {
  std::string out;
  std::string cell = dds::kDefaultCell;
  std::optional<double> timeout_s;
  std::optional<std::filesystem::path> dds_config;

  [[nodiscard]] bool to_stdout() const { return out == "-"; }
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg record", kDescription);
  CLI::App& app = line.app();
  app.add_option("--out", o.out, "the log to write (truncated); '-' for standard output")
      ->option_text("LOG.jsonl REQUIRED")
      ->required();
  add_cell_option(app, o.cell)->description("the cell to record; frames of other cells are ignored;\ndefault: thesis_cell");
  app.add_option("--timeout", o.timeout_s,
                 "end after S seconds without a frame of the cell (before\n"
                 "the first frame: S seconds after the start); default:\n"
                 "run until SIGINT or SIGTERM")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (o.out.empty()) return line.usage_error("--out needs a file name");
  return o;
}

// What the summary says.
struct Tally {
  std::uint64_t frames = 0;
  std::unordered_set<std::string> objects;
  std::int64_t first_t_ns = 0, last_t_ns = 0;
  std::uint64_t backwards = 0;                                   // frames whose stamp is before the previous one
  std::uint64_t missed = 0;                                      // sequence-number gaps, summed over sources
  std::map<dds_instance_handle_t, std::uint64_t> last_sequence;  // per source (writer)
  std::set<std::string> other_cells;
  std::uint64_t other_frames = 0;
};

// Writes the frames of the cell from a keep-all reader to the log and
// tallies them for the summary.
class Recorder {
 public:
  Recorder(const Options& o, dds_entity_t reader, std::ostream& out) : o_(o), reader_(reader), out_(out) {}

  // Takes what is there; returns the number of frames of the cell written.
  std::uint64_t drain() {
    constexpr int kBatch = 64;
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    std::uint64_t written = 0;
    while (!write_failed_) {
      const dds_return_t n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t k = 0; k < n && !write_failed_; ++k) {
        if (!infos[k].valid_data) continue;  // a source went away (unregistered): no frame
        if (record(infos[k], *static_cast<const sg_msgs_msg_dds__PoseArray_*>(samples[k]))) ++written;
      }
      dds_return_loan(reader_, samples, n);
    }
    return written;
  }

  [[nodiscard]] bool write_failed() const { return write_failed_; }
  [[nodiscard]] const Tally& tally() const { return tally_; }

 private:
  // Writes one sample if it is of the cell; whether it was.
  bool record(const dds_sample_info_t& info, const sg_msgs_msg_dds__PoseArray_& msg) {
    if (o_.cell != msg.cell) {
      ++tally_.other_frames;
      if (tally_.other_cells.size() < 8) tally_.other_cells.insert(msg.cell);
      return false;
    }
    const auto [it, first] = tally_.last_sequence.emplace(info.publication_handle, msg.sequence_number);
    if (!first) {
      if (msg.sequence_number > it->second + 1) tally_.missed += msg.sequence_number - it->second - 1;
      it->second = msg.sequence_number;
    }
    const io::LogFrame frame = dds::to_frame(msg);
    note_time(frame.t_ns);
    for (const io::LogObject& obj : frame.objects) tally_.objects.insert(obj.id);
    out_ << io::format_frame_line(frame) << '\n' << std::flush;
    if (!out_) {
      write_failed_ = true;
      return false;
    }
    ++tally_.frames;
    return true;
  }

  // The span of the stamps, and a warning the first time one goes back.
  void note_time(std::int64_t t_ns) {
    if (tally_.frames == 0) {
      tally_.first_t_ns = tally_.last_t_ns = t_ns;
    } else if (t_ns < tally_.last_t_ns) {
      if (tally_.backwards == 0) {
        std::cerr << "sg record: warning: a frame's stamp t=" << io::exact_seconds_text(t_ns)
                  << " is before the previous one (" << io::exact_seconds_text(tally_.last_t_ns)
                  << "); written as received, but sg eval and sg replay skip such frames "
                  << "(two sources in one cell, or a source restarted?)\n";
      }
      ++tally_.backwards;
    }
    tally_.last_t_ns = std::max(tally_.last_t_ns, t_ns);
  }

  const Options& o_;
  dds_entity_t reader_;
  std::ostream& out_;
  Tally tally_;
  bool write_failed_ = false;
};

using Clock = std::chrono::steady_clock;

// Records until stopped, a write fails, or --timeout after the last frame;
// then what arrived before the stop too.
void record_until_done(const Options& o, const dds::Waiter& waiter, Recorder& recorder) {
  auto last_frame = Clock::now();
  const auto timeout = o.timeout_s
                           ? std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*o.timeout_s))
                           : Clock::duration::max();
  while (!stop_requested() && !recorder.write_failed()) {
    const auto now = Clock::now();
    if (timeout != Clock::duration::max() && now - last_frame >= timeout) break;
    auto wait = std::chrono::milliseconds(100);
    if (timeout != Clock::duration::max()) {
      wait = std::min(wait, std::chrono::duration_cast<std::chrono::milliseconds>(last_frame + timeout - now) +
                                std::chrono::milliseconds(1));
    }
    waiter.wait(wait);
    if (recorder.drain() > 0) last_frame = Clock::now();
  }
  if (!recorder.write_failed()) recorder.drain();
}

// The summary and the warnings, on stderr.
void print_summary(const Options& o, const Tally& tally, double wall_s, dds_entity_t reader) {
  std::string summary = "sg record: " + std::to_string(tally.frames) + " frames, " +
                        std::to_string(tally.objects.size()) + " objects";
  if (tally.frames > 0) {
    summary += ", t " + io::fixed_seconds_text(tally.first_t_ns, 3) + " to " +
               io::fixed_seconds_text(tally.last_t_ns, 3) + " (" +
               io::fixed_seconds_text(tally.last_t_ns - tally.first_t_ns, 3) + " s)";
  }
  summary += " of cell " + o.cell + " in " + fixed_text(wall_s, 3) + " s -> " + (o.to_stdout() ? "stdout" : o.out);
  if (stop_requested()) summary += " (stopped by signal)";
  if (o.timeout_s && !stop_requested()) summary += " (nothing for " + fixed_text(*o.timeout_s, 3) + " s)";
  std::cerr << summary << '\n';
  if (tally.missed > 0) {
    std::cerr << "sg record: warning: " << tally.missed
              << " frames missing (gaps in the sources' sequence numbers): the source sent them before this "
                 "recorder was matched, or its writer dropped them\n";
  }
  if (tally.backwards > 0) std::cerr << "sg record: warning: " << tally.backwards << " frames went back in time\n";
  dds_sample_lost_status_t lost{};
  if (dds_get_sample_lost_status(reader, &lost) == DDS_RETCODE_OK && lost.total_count > 0) {
    std::cerr << "sg record: warning: Cyclone DDS reported " << lost.total_count << " samples lost\n";
  }
  if (tally.frames == 0 && !tally.other_cells.empty()) {
    std::string cells;
    for (const std::string& c : tally.other_cells) cells += (cells.empty() ? "" : ", ") + c;
    std::cerr << "sg record: " << tally.other_frames << " frames of other cells were seen (" << cells
              << "); is --cell right?\n";
  }
}

// Opens the output, subscribes, records and sums up.
int run(const Options& o) {
  std::ofstream file;
  if (!o.to_stdout()) {
    file.open(o.out, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "sg record: cannot open " << o.out << " for writing (" << std::generic_category().message(errno)
                << ")\n";
      return cli::kExitBadInput;
    }
  }
  std::ostream& out = o.to_stdout() ? std::cout : file;
  install_stop_handlers();
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config);
  if (!participant) {
    std::cerr << "sg record: " << participant.error().message << '\n';
    return o.dds_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  // Keep-all: the topic's keep-last-1 would let a burst overwrite frames
  // before they are taken.
  Expected<dds_entity_t> reader = participant->reader(dds::Topic::kPoses, dds::Participant::kKeepAll);
  if (!reader) {
    std::cerr << "sg record: " << reader.error().message << '\n';
    return cli::kExitFailure;
  }
  const dds::Waiter waiter(*participant, {*reader});
  const std::string where = o.to_stdout() ? std::string("standard output") : o.out;
  std::cerr << "sg record: recording cell " << o.cell << " from " << dds::kPosesTopic << " to " << where << '\n';
  const auto started = Clock::now();
  Recorder recorder(o, *reader, out);
  record_until_done(o, waiter, recorder);
  out.flush();
  if (recorder.write_failed() || !out) {
    std::cerr << "sg record: writing " << where << " failed after " << recorder.tally().frames << " frames ("
              << std::generic_category().message(errno) << ")\n";
    return cli::kExitFailure;
  }
  print_summary(o, recorder.tally(), std::chrono::duration<double>(Clock::now() - started).count(), *reader);
  return cli::kExitOk;
}

}  // namespace

int record_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
