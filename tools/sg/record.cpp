// sg record: writes the live pose stream of a cell (rt/sg/<cell>/poses, every
// source of the cell) as a pose log (docs/SEMANTICS.md "Pose log"), one line
// per sample, flushed as it comes, so that the log is whole up to the last
// frame however the recorder ends; or, with --format mcap, the cell's poses,
// graphs, events, conditions, status and actions as an MCAP file of their
// serialized samples (docs/MCAP.md), chunk by chunk.

#include <dds/ddsi/ddsi_serdata.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <variant>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/dds/recording.hpp"
#include "sg/io/mcap.hpp"
#include "sg/io/text.hpp"
#include "sg/io/time_text.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Subscribes to the pose stream of one cell, rt/sg/<cell>/poses, and writes
every frame of every source of the cell as a pose log (JSON Lines,
docs/SEMANTICS.md "Pose log"; t = the sample's stamp, written exactly to the
nanosecond, epoch times too; "removed" = the ids the frame removes), one line
per frame, flushed at once. Ends on SIGINT or SIGTERM, or with --timeout;
prints a summary on stderr. Play the log back with 'sg replay', evaluate it
with 'sg eval'.
The reader keeps every sample (keep-all history), so a recorder misses no
frame a reliable source sent; gaps in a source's sequence numbers and stamps
that go back within a source (sources told apart by the samples' source
name) are warned of and counted in the summary. Exit 0 when the recording
ended normally, 1 on a DDS or write failure, 2 on bad arguments or an output
that cannot be opened.
With --format mcap (the default for an --out that ends in .mcap) it writes an
MCAP file instead (docs/MCAP.md), as rosbag2 would record the cell: the
samples of rt/sg/<cell>/poses, scene_graph, scene_graph_events, conditions,
status and actions as they came off the wire (CDR with its encapsulation
header), on channels named as ROS 2 names the topics (/sg/<cell>/poses),
each with its type's full .msg text as a ros2msg schema; log time = when the
sample was taken, publish time = its header's stamp. The messages go in
zstd-compressed chunks, each written whole once it holds --chunk-size bytes
or its first message is --chunk-seconds old, so a recorder killed at any
moment loses at most that last chunk; on SIGINT, SIGTERM or --timeout it
writes the summary and indexes that players seek by. Play the poses back
with 'sg replay', evaluate them with 'sg eval --poses'; open the file in
Foxglove, Lichtblick or 'ros2 bag'.)";

struct Options {
  std::string out;
  std::string format;  // "jsonl" or "mcap" (from --out's extension when not given)
  std::size_t chunk_size = std::size_t{1} << 20;
  double chunk_seconds = 1.0;
  std::string cell = dds::kDefaultCell;
  std::optional<double> timeout_s;
  std::optional<std::filesystem::path> dds_config;

  [[nodiscard]] bool to_stdout() const { return out == "-"; }
  [[nodiscard]] bool mcap() const { return format == "mcap"; }
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg record", kDescription);
  CLI::App& app = line.app();
  app.add_option("--out", o.out, "the log to write (truncated); '-' for standard output\n(jsonl only)")
      ->option_text("LOG.jsonl|REC.mcap REQUIRED")
      ->required();
  app.add_option("--format", o.format,
                 "jsonl: the pose log (poses only); mcap: an MCAP file of\n"
                 "every topic of the cell (docs/MCAP.md); default: mcap\n"
                 "when --out ends in .mcap, else jsonl")
      ->check(CLI::IsMember({"jsonl", "mcap"}))
      ->option_text("jsonl|mcap");
  app.add_option("--chunk-size", o.chunk_size,
                 "mcap: write a chunk once its messages reach N bytes\n"
                 "(uncompressed); default: 1048576 (1 MiB)")
      ->option_text("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 30));
  app.add_option("--chunk-seconds", o.chunk_seconds,
                 "mcap: write a chunk once its first message is S seconds\n"
                 "old, what a recorder killed loses at most; default: 1")
      ->option_text("S")
      ->check(cli::positive_number());
  add_cell_option(app, o.cell)->description("the cell to record (its topic rt/sg/<cell>/poses);\ndefault: thesis_cell");
  app.add_option("--timeout", o.timeout_s,
                 "end after S seconds without a frame of the cell (before\n"
                 "the first frame: S seconds after the start); default:\n"
                 "run until SIGINT or SIGTERM")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (o.out.empty()) return line.usage_error("--out needs a file name");
  if (o.format.empty()) o.format = std::filesystem::path(o.out).extension() == ".mcap" ? "mcap" : "jsonl";
  if (o.mcap() && o.to_stdout()) return line.usage_error("--format mcap writes a file, not standard output");
  return o;
}

// One source of the cell, told apart from the others by the samples'
// source name (a source that restarts keeps its name).
struct SourceTally {
  std::uint64_t frames = 0;
  std::uint64_t last_sequence = 0;
  std::int64_t last_t_ns = 0;
  std::uint64_t missed = 0;     // gaps in its sequence numbers
  std::uint64_t backwards = 0;  // frames whose stamp is before its previous one
};

// What the summary says.
struct Tally {
  std::uint64_t frames = 0;
  std::unordered_set<std::string> objects;
  std::int64_t first_t_ns = 0, last_t_ns = 0;
  // Frames before a frame already written, of any source: the log is no
  // longer in time order there, and sg eval and sg replay skip them.
  std::uint64_t out_of_order = 0;
  std::map<std::string, SourceTally, std::less<>> sources;
  std::uint64_t untracked_frames = 0;  // of sources beyond kMaxSources
};

// Sources whose sequence numbers and stamps are checked; the names come
// from the peers, so their number is bounded (sgd's status lists at most
// 256 sources too).
constexpr std::size_t kMaxSources = 256;

// "'a' 3, 'b' 1": the sources whose `count` is not 0.
std::string sources_text(const std::map<std::string, SourceTally, std::less<>>& sources,
                         std::uint64_t SourceTally::*count) {
  std::string out;
  for (const auto& [name, t] : sources) {
    if (t.*count == 0) continue;
    out += (out.empty() ? "" : ", ") + ("'" + io::printable(name) + "' " + std::to_string(t.*count));
  }
  return out;
}

// Tallies the frames of the cell for the summary, and warns of stamps that
// go back.
class FrameTally {
 public:
  void note(std::string_view source, std::uint64_t sequence, const io::LogFrame& frame) {
    note_source(source, sequence, frame.t_ns);
    note_time(source, frame.t_ns);
    for (const io::LogObject& obj : frame.objects) tally_.objects.insert(obj.id);
    ++tally_.frames;
  }
  [[nodiscard]] const Tally& tally() const { return tally_; }

 private:
  // The source's sequence numbers (a gap: frames it sent that this
  // recorder did not get) and its stamps (going back: a warning, the first
  // time for each source).
  void note_source(std::string_view name, std::uint64_t sequence, std::int64_t t_ns) {
    auto it = tally_.sources.find(name);
    if (it == tally_.sources.end()) {
      if (tally_.sources.size() >= kMaxSources) {
        ++tally_.untracked_frames;
        return;
      }
      it = tally_.sources.emplace(std::string(name), SourceTally{}).first;
    }
    SourceTally& s = it->second;
    if (s.frames > 0) {
      if (sequence > s.last_sequence + 1) s.missed += sequence - s.last_sequence - 1;
      if (t_ns < s.last_t_ns) {
        if (s.backwards == 0) {
          std::cerr << "sg record: warning: source '" << io::printable(name) << "': a frame's stamp t="
                    << io::exact_seconds_text(t_ns) << " is before its previous one ("
                    << io::exact_seconds_text(s.last_t_ns)
                    << "); written as received, but sg eval and sg replay skip such frames "
                    << "(did the source restart?)\n";
        }
        ++s.backwards;
      }
    }
    ++s.frames;
    s.last_sequence = sequence;
    s.last_t_ns = t_ns;
  }

  // The span of the stamps; a warning the first time a frame comes before
  // one of another source already written (within a source, note_source()
  // warns).
  void note_time(std::string_view source, std::int64_t t_ns) {
    if (tally_.frames == 0) {
      tally_.first_t_ns = tally_.last_t_ns = t_ns;
      last_source_ = source;
      return;
    }
    if (t_ns < tally_.last_t_ns) {
      if (!warned_order_ && source != last_source_) {
        warned_order_ = true;
        std::cerr << "sg record: warning: a frame of source '" << io::printable(source)
                  << "' (t=" << io::exact_seconds_text(t_ns) << ") is before one of source '"
                  << io::printable(last_source_) << "' already written (t=" << io::exact_seconds_text(tally_.last_t_ns)
                  << "); written as received, but sg eval and sg replay skip frames that go back "
                  << "(do the sources' clocks differ?)\n";
      }
      ++tally_.out_of_order;
      return;
    }
    tally_.last_t_ns = t_ns;
    last_source_ = source;
  }

  Tally tally_;
  std::string last_source_;  // of the latest stamp written
  bool warned_order_ = false;
};

// Writes the frames of the cell from a keep-all reader to the log and
// tallies them for the summary.
class Recorder {
 public:
  Recorder(dds_entity_t reader, std::ostream& out) : reader_(reader), out_(out) {}

  // Takes what is there; returns the number of frames written.
  std::uint64_t drain() {
    constexpr int kBatch = 64;
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    std::uint64_t written = 0;
    while (!write_failed_) {
      const dds_return_t n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t k = 0; k < n && !write_failed_; ++k) {
        if (!infos[k].valid_data) continue;  // a writer went away: no frame
        if (record(*static_cast<const sg_msgs_msg_dds__PoseArray_*>(samples[k]))) ++written;
      }
      dds_return_loan(reader_, samples, n);
    }
    return written;
  }
  Expected<Ok> tick() { return Ok{}; }
  Expected<Ok> finish() { return Ok{}; }

  [[nodiscard]] bool write_failed() const { return write_failed_; }
  [[nodiscard]] const Tally& tally() const { return tally_.tally(); }

 private:
  // Writes one sample; whether it was written.
  bool record(const sg_msgs_msg_dds__PoseArray_& msg) {
    const io::LogFrame frame = dds::to_frame(msg);
    out_ << io::format_frame_line(frame) << '\n' << std::flush;
    if (!out_) {
      write_failed_ = true;
      return false;
    }
    tally_.note(dds::text_of(msg.source_), msg.sequence_number_, frame);
    return true;
  }

  dds_entity_t reader_;
  std::ostream& out_;
  FrameTally tally_;
  bool write_failed_ = false;
};

// Writes every sample of the cell's recorded topics, serialized as it came,
// to an MCAP file, and tallies the frames of the poses for the summary.
class McapRecorder {
 public:
  struct Channel {
    dds::Topic topic;
    dds_entity_t reader;
    std::uint16_t id;
    std::uint32_t sequence = 0;  // the channel's messages, 1, 2, 3, ...
  };
  McapRecorder(std::unique_ptr<io::mcap::Writer> writer, std::vector<Channel> channels)
      : writer_(std::move(writer)), channels_(std::move(channels)) {}

  // Takes what is there on every topic; returns the number of pose frames
  // written.
  std::uint64_t drain() {
    std::uint64_t frames = 0;
    for (Channel& c : channels_) {
      constexpr std::uint32_t kBatch = 16;
      std::array<ddsi_serdata*, kBatch> data{};
      std::array<dds_sample_info_t, kBatch> infos{};
      while (error_.empty()) {
        const dds_return_t n = dds_takecdr(c.reader, data.data(), kBatch, infos.data(), DDS_ANY_STATE);
        if (n <= 0) break;
        const auto log_time = static_cast<std::uint64_t>(std::max<std::int64_t>(dds::wall_clock_ns(), 0));
        for (dds_return_t k = 0; k < n; ++k) {
          if (infos[k].valid_data && error_.empty()) {
            // As rmw_cyclonedds takes a serialized message: the sample's
            // bytes with their encapsulation header.
            bytes_.resize(ddsi_serdata_size(data[k]));
            ddsi_serdata_to_ser(data[k], 0, bytes_.size(), bytes_.data());
            if (write(c, log_time) && c.topic == dds::Topic::kPoses) ++frames;
          }
          ddsi_serdata_unref(data[k]);
        }
      }
    }
    return frames;
  }
  // Writes the open chunk once it is old.
  Expected<Ok> tick() {
    if (!error_.empty()) return Error{error_};
    Expected<Ok> ok = writer_->flush_if_older();
    if (!ok) error_ = ok.error().message;
    return ok;
  }
  // The last chunk, the summary and the indexes.
  Expected<Ok> finish() {
    if (!error_.empty()) return Error{error_};
    return writer_->close();
  }

  [[nodiscard]] bool write_failed() const { return !error_.empty(); }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const Tally& tally() const { return tally_.tally(); }
  [[nodiscard]] const io::mcap::Writer& writer() const { return *writer_; }
  [[nodiscard]] const std::vector<Channel>& channels() const { return channels_; }

 private:
  // Writes bytes_ as a message of `c`; whether it was written.
  bool write(Channel& c, std::uint64_t log_time) {
    const std::optional<std::int64_t> stamp = dds::header_stamp_ns(bytes_);
    const std::uint64_t publish_time = stamp && *stamp >= 0 ? static_cast<std::uint64_t>(*stamp) : log_time;
    if (c.topic == dds::Topic::kPoses) {
      std::string source;
      std::uint64_t sequence = 0;
      const Expected<io::LogFrame> frame = dds::pose_frame_from_cdr(bytes_, &source, &sequence);
      if (frame) tally_.note(source, sequence, *frame);  // Cyclone took it: it reads
    }
    const Expected<Ok> ok = writer_->write(c.id, ++c.sequence, log_time, publish_time, bytes_);
    if (!ok) error_ = ok.error().message;
    return ok.has_value();
  }

  std::unique_ptr<io::mcap::Writer> writer_;
  std::vector<Channel> channels_;
  std::vector<std::uint8_t> bytes_;
  FrameTally tally_;
  std::string error_;
};

using Clock = std::chrono::steady_clock;

// Records until stopped, a write fails, or --timeout after the last frame;
// then what arrived before the stop too.
template <typename R>
void record_until_done(const Options& o, const dds::Waiter& waiter, R& recorder) {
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
    (void)recorder.tick();  // a failure is the recorder's write_failed()
  }
  if (!recorder.write_failed()) recorder.drain();
}

// The summary and the warnings, on stderr.
void print_summary(const Options& o, const Tally& tally, double wall_s, const dds::Participant& participant,
                   dds_entity_t reader) {
  std::string summary = "sg record: " + std::to_string(tally.frames) + " frames, " +
                        std::to_string(tally.objects.size()) + " objects";
  if (tally.frames > 0) {
    summary += ", t " + io::fixed_seconds_text(tally.first_t_ns, 3) + " to " +
               io::fixed_seconds_text(tally.last_t_ns, 3) + " (" +
               io::fixed_seconds_text(tally.last_t_ns - tally.first_t_ns, 3) + " s)";
    // The first few names: enough to see which sources came.
    constexpr std::size_t kNamed = 8;
    std::string names;
    std::size_t named = 0;
    for (const auto& [name, t] : tally.sources) {
      if (named++ == kNamed) break;
      names += (names.empty() ? "'" : ", '") + io::printable(name) + "'";
    }
    if (tally.sources.size() > kNamed || tally.untracked_frames > 0) names += ", ...";
    const std::string n = tally.untracked_frames > 0 ? "over " + std::to_string(kMaxSources)
                                                     : std::to_string(tally.sources.size());
    summary += ", from " + n + (n == "1" ? " source (" : " sources (") + names + ")";
  }
  summary += " of cell " + o.cell + " in " + fixed_text(wall_s, 3) + " s -> " + (o.to_stdout() ? "stdout" : o.out);
  if (stop_requested()) summary += " (stopped by signal)";
  if (o.timeout_s && !stop_requested()) summary += " (nothing for " + fixed_text(*o.timeout_s, 3) + " s)";
  std::cerr << summary << '\n';
  std::uint64_t missed = 0, backwards = 0;
  for (const auto& [name, t] : tally.sources) {
    missed += t.missed;
    backwards += t.backwards;
  }
  if (missed > 0) {
    std::cerr << "sg record: warning: " << missed << " frames missing (gaps in the sources' sequence numbers: "
              << sources_text(tally.sources, &SourceTally::missed)
              << "): the source sent them before this recorder was matched, or its writer dropped them\n";
  }
  if (backwards > 0) {
    std::cerr << "sg record: warning: " << backwards << " frames went back in time within their source ("
              << sources_text(tally.sources, &SourceTally::backwards) << ")\n";
  }
  // Every frame that went back within its source is out of order too: say
  // more only when other sources' frames interleave out of order.
  if (tally.out_of_order > backwards) {
    std::cerr << "sg record: warning: in all, " << tally.out_of_order
              << " frames are before a frame written earlier: the log is not in time order there\n";
  }
  if (tally.untracked_frames > 0) {
    std::cerr << "sg record: warning: more than " << kMaxSources << " sources; the sequence numbers and stamps of "
              << tally.untracked_frames << " frames of the others were not checked\n";
  }
  dds_sample_lost_status_t lost{};
  if (dds_get_sample_lost_status(reader, &lost) == DDS_RETCODE_OK && lost.total_count > 0) {
    std::cerr << "sg record: warning: Cyclone DDS reported " << lost.total_count << " samples lost\n";
  }
  if (tally.frames == 0) {
    // The participant ran all along: discovery is done, the wait is short.
    std::string cells;
    for (const std::string& c : participant.cells_seen(std::chrono::milliseconds(500))) {
      if (c != o.cell) cells += (cells.empty() ? "" : ", ") + io::printable(c);
    }
    if (!cells.empty()) {
      std::cerr << "sg record: nothing came on " << dds::topic_name(dds::Topic::kPoses, o.cell)
                << ", but sgd runs for cells " << cells << " in this domain: is --cell right?\n";
    }
  }
}

// What the MCAP file holds, on stderr: messages by channel, chunks, bytes.
void print_mcap_summary(const Options& o, const McapRecorder& recorder) {
  const io::mcap::WriterTotals& t = recorder.writer().totals();
  std::string by_topic;
  for (const McapRecorder::Channel& c : recorder.channels()) {
    const std::string name = dds::ros_topic_name(c.topic, o.cell);
    by_topic += (by_topic.empty() ? "" : ", ") + name.substr(name.rfind('/') + 1) + " " + std::to_string(c.sequence);
  }
  std::cerr << "sg record: " << o.out << ": " << t.messages << " messages (" << by_topic << ") in " << t.chunks
            << " zstd chunks, " << t.message_bytes << " bytes of CDR, " << t.uncompressed_bytes
            << " bytes of records compressed to " << t.compressed_bytes << ", file " << t.file_bytes << " bytes\n";
}

// Opens the MCAP file and its channels, one reader per recorded topic.
Expected<McapRecorder> open_mcap(const Options& o, const dds::Participant& participant) {
  io::mcap::WriterOptions options;
  options.library = "sg record";
  options.chunk_size = o.chunk_size;
  options.chunk_age = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(o.chunk_seconds));
  Expected<std::unique_ptr<io::mcap::Writer>> writer = io::mcap::Writer::create(o.out, options);
  if (!writer) return writer.error();
  std::vector<McapRecorder::Channel> channels;
  for (const dds::RecordedTopic& t : dds::recorded_topics()) {
    Expected<std::uint16_t> schema =
        (*writer)->add_schema(t.ros_type, "ros2msg", std::string(dds::message_definition(t.ros_type)));
    if (!schema) return schema.error();
    Expected<std::uint16_t> channel = (*writer)->add_channel(
        *schema, dds::ros_topic_name(t.topic, o.cell), "cdr", {{"offered_qos_profiles", dds::offered_qos_profiles(t)}});
    if (!channel) return channel.error();
    // Keep-all, as for the pose log: no sample is overwritten before it is
    // taken; the other policies are the topic's, so every peer matches.
    Expected<dds_entity_t> reader = participant.reader(t.topic, dds::Participant::kKeepAll);
    if (!reader) return reader.error();
    channels.push_back({t.topic, *reader, *channel});
  }
  return McapRecorder(std::move(*writer), std::move(channels));
}

// Opens the output, subscribes, records and sums up.
int run(const Options& o) {
  std::ofstream file;
  if (!o.to_stdout() && !o.mcap()) {
    file.open(o.out, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "sg record: cannot open " << o.out << " for writing (" << std::generic_category().message(errno)
                << ")\n";
      return cli::kExitBadInput;
    }
  }
  std::ostream& out = o.to_stdout() ? std::cout : file;
  install_stop_handlers();
  bool bad_config = false;
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config, o.cell, &bad_config);
  if (!participant) {
    std::cerr << "sg record: " << participant.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  const std::string where = o.to_stdout() ? std::string("standard output") : o.out;
  const auto started = Clock::now();
  if (o.mcap()) {
    Expected<McapRecorder> recorder = open_mcap(o, *participant);
    if (!recorder) {
      std::cerr << "sg record: " << recorder.error().message << '\n';
      return recorder.error().message.find("cannot open") != std::string::npos ? cli::kExitBadInput
                                                                               : cli::kExitFailure;
    }
    const std::vector<McapRecorder::Channel>& channels = recorder->channels();
    const dds::Waiter waiter(*participant, {channels[0].reader, channels[1].reader, channels[2].reader,
                                            channels[3].reader, channels[4].reader, channels[5].reader});
    std::cerr << "sg record: recording cell " << o.cell << " (" << channels.size() << " topics, "
              << dds::topic_name(dds::Topic::kPoses, o.cell) << " and the others) to " << where << " as MCAP\n";
    record_until_done(o, waiter, *recorder);
    const Expected<Ok> closed = recorder->finish();
    if (!closed) {
      std::cerr << "sg record: " << closed.error().message << " (after " << recorder->tally().frames
                << " frames)\n";
      return cli::kExitFailure;
    }
    print_summary(o, recorder->tally(), std::chrono::duration<double>(Clock::now() - started).count(), *participant,
                  channels[0].reader);
    print_mcap_summary(o, *recorder);
    return cli::kExitOk;
  }
  // Keep-all: the topic's keep-last history would let a burst overwrite
  // frames before they are taken.
  Expected<dds_entity_t> reader = participant->reader(dds::Topic::kPoses, dds::Participant::kKeepAll);
  if (!reader) {
    std::cerr << "sg record: " << reader.error().message << '\n';
    return cli::kExitFailure;
  }
  const dds::Waiter waiter(*participant, {*reader});
  std::cerr << "sg record: recording cell " << o.cell << " from " << dds::topic_name(dds::Topic::kPoses, o.cell)
            << " to " << where << '\n';
  Recorder recorder(*reader, out);
  record_until_done(o, waiter, recorder);
  out.flush();
  if (recorder.write_failed() || !out) {
    std::cerr << "sg record: writing " << where << " failed after " << recorder.tally().frames << " frames ("
              << std::generic_category().message(errno) << ")\n";
    return cli::kExitFailure;
  }
  print_summary(o, recorder.tally(), std::chrono::duration<double>(Clock::now() - started).count(), *participant,
                *reader);
  return cli::kExitOk;
}

}  // namespace

int record_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
