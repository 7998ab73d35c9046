// sg record: writes the live pose stream of a cell (rt/sg/poses) as a pose
// log (docs/SEMANTICS.md "Pose log"), one line per sample, flushed as it comes, so that the log is
// whole up to the last frame however the recorder ends.

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <unordered_set>

#include "sg/io/cli.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/time_text.hpp"
#include "sg/suggest.hpp"

namespace sg::tools {
namespace {

constexpr const char* kUsage = R"(usage: sg record --out LOG.jsonl [--cell NAME] [--timeout S] [--dds-config FILE.xml]

Subscribes to the pose stream rt/sg/poses and writes every frame of one cell
as a pose log (JSON Lines, docs/SEMANTICS.md "Pose log"; t = the sample's stamp, written exactly
to the nanosecond, epoch times too), one line per frame, flushed at once. Ends on SIGINT or SIGTERM, or with --timeout; prints
a summary on stderr. Play the log back with 'sg replay', evaluate it with
'sg eval'.

  --out LOG.jsonl     the log to write (truncated); '-' for standard output
  --cell NAME         the cell to record; frames of other cells are ignored;
                      default: thesis_cell
  --timeout S         end after S seconds without a frame of the cell (before
                      the first frame: S seconds after the start); default:
                      run until SIGINT or SIGTERM
  --dds-config XML    a Cyclone DDS config (e.g. config/dds/loopback.xml);
                      default: CYCLONEDDS_URI or Cyclone's own defaults

The reader keeps every sample (keep-all history), so a recorder misses no
frame a reliable source sent; gaps in a source's sequence numbers are
counted in the summary. Exit 0 when the recording ended normally, 1 on a
DDS or write failure, 2 on bad arguments or an output that cannot be opened.
)";

int usage_error(const std::string& message) {
  std::cerr << "sg record: " << message << "\n(run 'sg record --help' for the options)\n";
  return cli::kExitBadInput;
}

struct Options {
  std::string out;
  std::string cell = dds::kDefaultCell;
  std::optional<double> timeout_s;
  std::optional<std::filesystem::path> dds_config;
};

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

}  // namespace

int record_main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return cli::kExitOk;
    }
    const bool known = a == "--out" || a == "--cell" || a == "--timeout" || a == "--dds-config";
    if (!known) {
      if (!a.starts_with("-"))
        return usage_error("unexpected argument '" + std::string(a) + "'; the log is given with --out");
      return usage_error("unknown option '" + std::string(a) + "'" +
                         did_you_mean(a, {"--out", "--cell", "--timeout", "--dds-config", "--help"}));
    }
    if (i + 1 >= argc) return usage_error(std::string(a) + " needs a value");
    const std::string_view v = argv[++i];
    if (a == "--out") {
      if (v.empty()) return usage_error("--out needs a file name");
      opt.out = std::string(v);
    } else if (a == "--cell") {
      if (const std::string why = check_cell_name(v); !why.empty()) return usage_error(why);
      opt.cell = std::string(v);
    } else if (a == "--timeout") {
      opt.timeout_s = cli::parse_number(v);
      if (!opt.timeout_s || *opt.timeout_s <= 0) {
        return usage_error("--timeout needs a positive number of seconds, not '" + std::string(v) + "'");
      }
    } else if (a == "--dds-config") {
      if (const std::string why = check_dds_config(std::string(v)); !why.empty()) return usage_error(why);
      opt.dds_config = std::string(v);
    }
  }
  if (opt.out.empty()) return usage_error("--out LOG.jsonl is required");

  const bool to_stdout = opt.out == "-";
  std::ofstream file;
  if (!to_stdout) {
    file.open(opt.out, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "sg record: cannot open " << opt.out << " for writing (" << std::generic_category().message(errno)
                << ")\n";
      return cli::kExitBadInput;
    }
  }
  std::ostream& out = to_stdout ? std::cout : file;

  install_stop_handlers();
  Expected<dds::Participant> participant = dds::Participant::create(opt.dds_config);
  if (!participant) {
    std::cerr << "sg record: " << participant.error().message << '\n';
    return opt.dds_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  // Keep-all: the topic's keep-last-1 would let a burst overwrite frames
  // before they are taken.
  Expected<dds_entity_t> reader = participant->reader(dds::Topic::kPoses, dds::Participant::kKeepAll);
  if (!reader) {
    std::cerr << "sg record: " << reader.error().message << '\n';
    return cli::kExitFailure;
  }
  const dds::Waiter waiter(*participant, {*reader});
  std::cerr << "sg record: recording cell " << opt.cell << " from " << dds::kPosesTopic << " to "
            << (to_stdout ? std::string("standard output") : opt.out) << '\n';

  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  auto last_frame = started;
  const auto timeout = opt.timeout_s
                           ? std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*opt.timeout_s))
                           : Clock::duration::max();
  Tally tally;
  bool write_failed = false;

  // Takes what is there; returns the number of frames of the cell written.
  auto drain = [&]() {
    constexpr int kBatch = 64;
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    std::uint64_t written = 0;
    while (!write_failed) {
      const dds_return_t n = dds_take(*reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t k = 0; k < n; ++k) {
        if (!infos[k].valid_data) continue;  // a source went away (unregistered): no frame
        const auto& msg = *static_cast<const sg_msgs_msg_dds__PoseArray_*>(samples[k]);
        if (opt.cell != msg.cell) {
          ++tally.other_frames;
          if (tally.other_cells.size() < 8) tally.other_cells.insert(msg.cell);
          continue;
        }
        const auto [it, first] = tally.last_sequence.emplace(infos[k].publication_handle, msg.sequence_number);
        if (!first) {
          if (msg.sequence_number > it->second + 1) tally.missed += msg.sequence_number - it->second - 1;
          it->second = msg.sequence_number;
        }
        const io::LogFrame frame = dds::to_frame(msg);
        if (tally.frames == 0) {
          tally.first_t_ns = tally.last_t_ns = frame.t_ns;
        } else if (frame.t_ns < tally.last_t_ns) {
          if (tally.backwards == 0) {
            std::cerr << "sg record: warning: a frame's stamp t=" << io::exact_seconds_text(frame.t_ns)
                      << " is before the previous one (" << io::exact_seconds_text(tally.last_t_ns)
                      << "); written as received, but sg eval and sg replay skip such frames "
                      << "(two sources in one cell, or a source restarted?)\n";
          }
          ++tally.backwards;
        }
        tally.last_t_ns = std::max(tally.last_t_ns, frame.t_ns);
        for (const io::LogObject& o : frame.objects) tally.objects.insert(o.id);
        out << io::format_frame_line(frame) << '\n' << std::flush;
        if (!out) {
          write_failed = true;
          break;
        }
        ++tally.frames;
        ++written;
      }
      dds_return_loan(*reader, samples, n);
    }
    return written;
  };

  while (!stop_requested() && !write_failed) {
    const auto now = Clock::now();
    if (timeout != Clock::duration::max() && now - last_frame >= timeout) break;
    auto wait = std::chrono::milliseconds(100);
    if (timeout != Clock::duration::max()) {
      wait = std::min(wait, std::chrono::duration_cast<std::chrono::milliseconds>(last_frame + timeout - now) +
                                std::chrono::milliseconds(1));
    }
    waiter.wait(wait);
    if (drain() > 0) last_frame = Clock::now();
  }
  // What arrived before the stop is in the reader: write it too.
  if (!write_failed) drain();
  out.flush();
  if (write_failed || !out) {
    std::cerr << "sg record: writing " << (to_stdout ? std::string("standard output") : opt.out) << " failed after "
              << tally.frames << " frames (" << std::generic_category().message(errno) << ")\n";
    return cli::kExitFailure;
  }

  const double wall = std::chrono::duration<double>(Clock::now() - started).count();
  std::ostringstream summary;
  summary << std::fixed << std::setprecision(3) << "sg record: " << tally.frames << " frames, " << tally.objects.size()
          << " objects";
  if (tally.frames > 0) {
    summary << ", t " << io::fixed_seconds_text(tally.first_t_ns, 3) << " to "
            << io::fixed_seconds_text(tally.last_t_ns, 3) << " ("
            << io::fixed_seconds_text(tally.last_t_ns - tally.first_t_ns, 3) << " s)";
  }
  summary << " of cell " << opt.cell << " in " << wall << " s -> " << (to_stdout ? std::string("stdout") : opt.out);
  if (stop_requested()) summary << " (stopped by signal)";
  if (timeout != Clock::duration::max() && !stop_requested()) summary << " (nothing for " << *opt.timeout_s << " s)";
  std::cerr << summary.str() << '\n';
  if (tally.missed > 0) {
    std::cerr << "sg record: warning: " << tally.missed
              << " frames missing (gaps in the sources' sequence numbers): the source sent them before this "
                 "recorder was matched, or its writer dropped them\n";
  }
  if (tally.backwards > 0) std::cerr << "sg record: warning: " << tally.backwards << " frames went back in time\n";
  dds_sample_lost_status_t lost{};
  if (dds_get_sample_lost_status(*reader, &lost) == DDS_RETCODE_OK && lost.total_count > 0) {
    std::cerr << "sg record: warning: Cyclone DDS reported " << lost.total_count << " samples lost\n";
  }
  if (tally.frames == 0 && !tally.other_cells.empty()) {
    std::string cells;
    for (const std::string& c : tally.other_cells) cells += (cells.empty() ? "" : ", ") + c;
    std::cerr << "sg record: " << tally.other_frames << " frames of other cells were seen (" << cells
              << "); is --cell right?\n";
  }
  return cli::kExitOk;
}

}  // namespace sg::tools
