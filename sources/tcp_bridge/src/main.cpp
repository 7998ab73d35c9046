// sg-bridge-tcp: a TCP client of a pose server (a PyRep/CoppeliaSim script,
// a robot controller) that streams frames of numbers; publishes each good
// frame as a PoseArray on rt/sg/poses. Protocol, map, status and exit codes:
// docs/BRIDGE.md. Not real-time code: one thread, DDS and sockets.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/number_text.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/bridge/frame.hpp"
#include "sg/bridge/map.hpp"
#include "sg/cell_config.hpp"
#include "sg/suggest.hpp"
#include "tcp_client.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using sg::bridge::Deframer;
using sg::bridge::FrameErrorKind;
using sg::bridge::Framing;

constexpr const char* kTool = "sg-bridge-tcp";

constexpr std::string_view kUsage = R"(usage: sg-bridge-tcp --connect HOST:PORT --map MAP.toml [options]

Connects as a TCP client to a server that streams frames of numbers (per
object x y z, rotations about x y z, and for grippers a state; docs/BRIDGE.md)
and publishes each good frame as poses on rt/sg/poses (DDS), stamped with its
time field read exactly to the nanosecond (Unix epoch times too), or without
one with the time since the bridge started. Bad, oversized and truncated
frames are reported and skipped; a lost connection is retried with
exponential back-off. It connects only to the address given.

  --connect HOST:PORT   the server (IPv6: [ADDR]:PORT)
  --map MAP.toml        what the numbers are: objects in frame order, types,
                        Euler convention, units, time field, gripper state
  --framing F           newline (default): one frame a line; length: a 4-byte
                        big-endian payload length, then the payload
  --max-frame-bytes N   the largest payload taken (default: the map's
                        max_frame_bytes, else 65536); longer frames are skipped
  --timeout S           no byte for S seconds means the connection is lost
                        (default 5; 0: never); also the connect time-out
  --retry-initial S     the first wait before reconnecting (default 0.5)
  --retry-max S         the longest wait (default 10); each failed attempt
                        doubles the wait, a connection that delivered a good
                        frame resets it
  --jitter F            each wait times a random factor in [1-F, 1+F]
                        (0 <= F < 1; default 0: waits as stated)
  --status-interval S   a status line every S seconds (default 5; 0: only on
                        changes of state)
  --config CELL.toml    check the map's types against this cell (default: no
                        check here; sgd refuses unknown types)
  --cell NAME           the cell key of the samples (default: thesis_cell)
  --dds-config XML      a Cyclone DDS config (e.g. config/dds/loopback.xml);
                        default: CYCLONEDDS_URI or Cyclone's own defaults
  --reader-wait S       before connecting, wait up to S s for a subscriber of
                        rt/sg/poses (default 2)
  -h, --help            this text

Exit status: 0 stopped by SIGINT or SIGTERM; 1 DDS failed; 2 a bad command
line, map, cell config or DDS config file (the message names file and line).
)";

int usage_error(const std::string& message) {
  std::cerr << kTool << ": " << message << "\n(run 'sg-bridge-tcp --help' for the options)\n";
  return sg::cli::kExitBadInput;
}

struct Options {
  std::optional<sg::bridge::Endpoint> endpoint;
  std::filesystem::path map;
  std::optional<std::filesystem::path> config;
  Framing framing = Framing::kNewline;
  std::optional<std::size_t> max_frame_bytes;
  double timeout_s = 5;
  double retry_initial_s = 0.5;
  double retry_max_s = 10;
  double jitter = 0;
  double status_interval_s = 5;
  double reader_wait_s = 2;
  sg::tools::PosePublisherOptions publisher;
};

// Returns an exit code to stop with, or nullopt to go on.
std::optional<int> parse_options(int argc, char** argv, Options& o) {
  const std::vector<std::string_view> known = {
      "--connect",     "--map",           "--framing",   "--max-frame-bytes", "--timeout",
      "--retry-initial", "--retry-max",   "--jitter",    "--status-interval", "--config",
      "--cell",        "--dds-config",    "--reader-wait", "--help"};
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return sg::cli::kExitOk;
    }
    if (std::find(known.begin(), known.end(), a) == known.end()) {
      return usage_error("unknown option '" + std::string(a) + "'" + sg::did_you_mean(a, known));
    }
    if (i + 1 >= argc) return usage_error(std::string(a) + " needs a value");
    const std::string_view v = argv[++i];
    auto seconds = [&](double& out, bool zero_ok) -> bool {
      const std::optional<double> s = sg::cli::parse_number(v);
      if (!s || *s < 0 || (!zero_ok && *s == 0) || *s > 86400) return false;
      out = *s;
      return true;
    };
    if (a == "--connect") {
      std::string why;
      o.endpoint = sg::bridge::parse_endpoint(v, why);
      if (!o.endpoint) return usage_error("--connect '" + std::string(v) + "': " + why);
    } else if (a == "--map") {
      o.map = std::string(v);
    } else if (a == "--config") {
      o.config = std::string(v);
    } else if (a == "--framing") {
      if (v == "newline") {
        o.framing = Framing::kNewline;
      } else if (v == "length") {
        o.framing = Framing::kLength;
      } else {
        return usage_error("--framing must be newline or length, not '" + std::string(v) + "'" +
                           sg::did_you_mean(v, {"newline", "length"}));
      }
    } else if (a == "--max-frame-bytes") {
      const std::optional<double> n = sg::cli::parse_number(v);
      if (!n || *n < 16 || *n > static_cast<double>(sg::bridge::kMaxFrameBytesLimit) || std::floor(*n) != *n) {
        return usage_error("--max-frame-bytes must be an integer from 16 to " +
                           std::to_string(sg::bridge::kMaxFrameBytesLimit) + ", not '" + std::string(v) + "'");
      }
      o.max_frame_bytes = static_cast<std::size_t>(*n);
    } else if (a == "--timeout") {
      if (!seconds(o.timeout_s, true)) return usage_error("--timeout needs seconds >= 0, not '" + std::string(v) + "'");
    } else if (a == "--retry-initial") {
      if (!seconds(o.retry_initial_s, false) || o.retry_initial_s < 0.001) {
        return usage_error("--retry-initial needs seconds >= 0.001, not '" + std::string(v) + "'");
      }
    } else if (a == "--retry-max") {
      if (!seconds(o.retry_max_s, false)) return usage_error("--retry-max needs seconds > 0, not '" + std::string(v) + "'");
    } else if (a == "--jitter") {
      const std::optional<double> j = sg::cli::parse_number(v);
      if (!j || *j < 0 || *j >= 1) return usage_error("--jitter needs a fraction 0 <= F < 1, not '" + std::string(v) + "'");
      o.jitter = *j;
    } else if (a == "--status-interval") {
      if (!seconds(o.status_interval_s, true)) {
        return usage_error("--status-interval needs seconds >= 0, not '" + std::string(v) + "'");
      }
    } else if (a == "--reader-wait") {
      if (!seconds(o.reader_wait_s, true)) return usage_error("--reader-wait needs seconds >= 0, not '" + std::string(v) + "'");
    } else if (a == "--cell") {
      if (const std::string why = sg::tools::check_cell_name(v); !why.empty()) return usage_error(why);
      o.publisher.cell = std::string(v);
    } else if (a == "--dds-config") {
      if (const std::string why = sg::tools::check_dds_config(std::string(v)); !why.empty()) return usage_error(why);
      o.publisher.dds_config = std::string(v);
    }
  }
  if (!o.endpoint) return usage_error("--connect HOST:PORT is required");
  if (o.map.empty()) return usage_error("--map MAP.toml is required");
  if (o.retry_max_s < o.retry_initial_s) {
    return usage_error("--retry-max (" + sg::fixed_text(o.retry_max_s, 3) + " s) is below --retry-initial (" +
                       sg::fixed_text(o.retry_initial_s, 3) + " s)");
  }
  return std::nullopt;
}

// Why frames were skipped, counted.
enum Skip : std::size_t {
  kWrongCount, kNotANumber, kNonFinite, kBadGripper, kSyntax, kEmpty, kTimeRange, kOversized, kTruncated, kSkipKinds
};
constexpr std::array<const char*, kSkipKinds> kSkipNames = {"wrong count", "not a number", "non-finite",
                                                            "bad gripper value", "syntax", "empty",
                                                            "time out of range", "oversized", "truncated"};

Skip skip_of(FrameErrorKind k) {
  switch (k) {
    case FrameErrorKind::kTooFewNumbers:
    case FrameErrorKind::kTooManyNumbers:
      return kWrongCount;
    case FrameErrorKind::kNotANumber:
      return kNotANumber;
    case FrameErrorKind::kNonFinite:
      return kNonFinite;
    case FrameErrorKind::kBadGripperValue:
      return kBadGripper;
    case FrameErrorKind::kEmpty:
      return kEmpty;
    case FrameErrorKind::kTimeOutOfRange:
      return kTimeRange;
    default:
      return kSyntax;
  }
}

// At most kBurst reports at once and kPerSecond on average; the rest are
// counted and said in the next status line.
class ReportLimiter {
 public:
  static constexpr double kPerSecond = 10;
  static constexpr double kBurst = 10;
  bool allow() {
    const Clock::time_point now = Clock::now();
    tokens_ = std::min(kBurst, tokens_ + std::chrono::duration<double>(now - last_).count() * kPerSecond);
    last_ = now;
    if (tokens_ >= 1) {
      tokens_ -= 1;
      return true;
    }
    ++suppressed_;
    return false;
  }
  std::uint64_t take_suppressed() { return std::exchange(suppressed_, 0); }

 private:
  double tokens_ = kBurst;
  Clock::time_point last_ = Clock::now();
  std::uint64_t suppressed_ = 0;
};

class Bridge {
 public:
  Bridge(Options options, sg::bridge::Map map, sg::tools::PosePublisher publisher)
      : o_(std::move(options)), map_(std::move(map)), publisher_(std::move(publisher)),
        deframer_(o_.framing, o_.max_frame_bytes.value_or(map_.max_frame_bytes)), read_buffer_(std::size_t{64} * 1024),
        rng_(std::random_device{}()) {
    sg::bridge::prepare_frame(map_, frame_);
    log_frame_.objects.resize(map_.objects.size());
    for (std::size_t i = 0; i < map_.objects.size(); ++i) {
      log_frame_.objects[i].id = map_.objects[i].id;
      log_frame_.objects[i].type = map_.objects[i].type;
    }
    next_status_ = Clock::now() + status_period();
  }

  int run() {
    say("publishing cell " + o_.publisher.cell + " on rt/sg/poses from " + o_.endpoint->str() + " (" +
        std::to_string(map_.objects.size()) + " objects, " + std::to_string(map_.numbers) + " numbers a frame, " +
        (o_.framing == Framing::kNewline ? "newline" : "length-prefixed") + " framing, at most " +
        std::to_string(deframer_.max_payload()) + " bytes a frame, euler " + map_.euler_name + ")");
    double wait_s = o_.retry_initial_s;
    std::uint64_t attempts = 0;
    while (!sg::tools::stop_requested()) {
      ++attempts;
      state_ = "connecting";
      say("connecting to " + o_.endpoint->str() + " (attempt " + std::to_string(attempts) + ")");
      const auto connect_timeout = o_.timeout_s > 0 ? std::chrono::milliseconds(static_cast<long>(o_.timeout_s * 1000))
                                                    : std::chrono::milliseconds(5000);
      const std::string failed =
          connection_.connect(*o_.endpoint, connect_timeout, [] { return sg::tools::stop_requested(); });
      if (sg::tools::stop_requested()) break;
      std::string reason;
      if (!failed.empty()) {
        ++failed_attempts_;
        reason = "cannot connect to " + o_.endpoint->str() + ": " + failed;
      } else {
        ++connections_;
        attempts = 0;
        state_ = "connected";
        say("connected to " + o_.endpoint->str() + (connections_ > 1 ? " (reconnect " + std::to_string(connections_ - 1) + ")" : ""));
        const std::uint64_t published_before = published_;
        reason = serve();
        connection_.close();
        if (dds_failed_) return sg::cli::kExitFailure;
        if (sg::tools::stop_requested()) break;
        reason = "disconnected from " + o_.endpoint->str() + ": " + reason;
        if (published_ > published_before) wait_s = o_.retry_initial_s;  // it worked: start over
      }
      const double jittered = o_.jitter > 0 ? wait_s * std::uniform_real_distribution<double>(1 - o_.jitter, 1 + o_.jitter)(rng_)
                                            : wait_s;
      state_ = "retrying";
      say(reason + "; retrying in " + sg::fixed_text(jittered, 3) + " s");
      wait_s = std::min(o_.retry_max_s, wait_s * 2);
      const Clock::time_point until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                         std::chrono::duration<double>(jittered));
      while (!sg::tools::stop_requested() && Clock::now() < until) {
        sg::tools::sleep_until(std::min(until, Clock::now() + 100ms));
        maybe_status();
      }
    }
    connection_.close();
    state_ = "stopped";
    publisher_.finish();
    say("stopped by signal: " + counters());
    return sg::cli::kExitOk;
  }

 private:
  Clock::duration status_period() const {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.status_interval_s));
  }

  void say(const std::string& line) { std::cerr << kTool << ": " << line << std::endl; }

  std::string counters() {
    std::uint64_t skipped = 0;
    for (const std::uint64_t s : skipped_) skipped += s;
    std::string out = "frames in " + std::to_string(frames_in_) + ", published " + std::to_string(published_) +
                      ", skipped " + std::to_string(skipped);
    if (skipped > 0) {
      std::string by;
      for (std::size_t k = 0; k < kSkipKinds; ++k) {
        if (skipped_[k] == 0) continue;
        if (!by.empty()) by += ", ";
        by += kSkipNames[k] + std::string(" ") + std::to_string(skipped_[k]);
      }
      out += " (" + by + ")";
    }
    out += ", reconnects " + std::to_string(connections_ > 0 ? connections_ - 1 : 0) + ", failed connects " +
           std::to_string(failed_attempts_);
    if (const std::uint64_t s = limiter_.take_suppressed(); s > 0) {
      out += ", " + std::to_string(s) + " frame reports suppressed (at most " +
             std::to_string(static_cast<int>(ReportLimiter::kPerSecond)) + " a second)";
    }
    return out;
  }

  void maybe_status() {
    if (o_.status_interval_s <= 0 || Clock::now() < next_status_) return;
    next_status_ = Clock::now() + status_period();
    say("status: " + state_ + ", " + counters());
  }

  void skip(Skip why, const std::string& message) {
    ++skipped_[why];
    if (limiter_.allow()) say("frame " + std::to_string(frames_in_) + ": skipped: " + message);
  }

  // Reads and publishes until the connection ends; returns why it ended.
  std::string serve() {
    deframer_.reset();
    Clock::time_point last_byte = Clock::now();
    const auto timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.timeout_s));
    while (!sg::tools::stop_requested()) {
      std::size_t got = 0;
      std::string why;
      const auto r = connection_.read(read_buffer_.data(), read_buffer_.size(), 100ms, got, why);
      maybe_status();
      if (r == sg::bridge::TcpConnection::Read::kNothing) {
        if (o_.timeout_s > 0 && Clock::now() - last_byte > timeout) {
          return truncated_or("no data for " + sg::fixed_text(o_.timeout_s, 3) + " s");
        }
        continue;
      }
      if (r == sg::bridge::TcpConnection::Read::kClosed) return truncated_or("closed by the server");
      if (r == sg::bridge::TcpConnection::Read::kError) return truncated_or(why);
      last_byte = Clock::now();
      std::string_view bytes(read_buffer_.data(), got);
      while (!bytes.empty()) {
        const Deframer::Event e = deframer_.next(bytes);
        if (e.kind == Deframer::Event::Kind::kNone) break;
        ++frames_in_;
        if (e.kind == Deframer::Event::Kind::kOversized) {
          skip(kOversized, e.declared > 0
                               ? "oversized: the length prefix says " + std::to_string(e.declared) +
                                     " bytes, more than the maximum " + std::to_string(deframer_.max_payload()) +
                                     "; skipping them unread"
                               : "oversized: more than " + std::to_string(deframer_.max_payload()) +
                                     " bytes without a newline; skipping to the next newline");
          continue;
        }
        const sg::bridge::FrameError err = sg::bridge::parse_frame(e.payload, map_, frame_);
        if (err) {
          skip(skip_of(err.kind), sg::bridge::describe(err, map_, e.payload));
          continue;
        }
        // Without a time field: the time since the bridge started (steady
        // clock), in integer nanoseconds.
        const std::int64_t t_ns =
            frame_.has_time ? frame_.t_ns
                            : std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - started_).count();
        if (const std::string problem = sg::dds::stamp_range_problem(t_ns); !problem.empty()) {
          skip(kTimeRange, (frame_.has_time ? "number 1 of " + std::to_string(map_.numbers) + " (time): "
                                            : std::string("the time since the bridge started: ")) +
                               problem);
          continue;
        }
        if (!publish(t_ns)) return "DDS failure";
      }
    }
    return "stopped";
  }

  // A connection that ended mid-frame truncated that frame: report it.
  std::string truncated_or(const std::string& reason) {
    if (deframer_.mid_frame()) {
      ++frames_in_;
      const std::uint64_t expected = deframer_.expected_bytes();
      skip(kTruncated, "truncated: the connection ended (" + reason + ") after " +
                           std::to_string(deframer_.pending_bytes()) + " bytes of it" +
                           (expected > 0 ? " (of " + std::to_string(expected) + " with the prefix)" : ""));
      deframer_.reset();
    }
    return reason;
  }

  bool publish(std::int64_t t_ns) {
    log_frame_.t_ns = t_ns;
    for (std::size_t i = 0; i < frame_.samples.size(); ++i) {
      const sg::PoseSample& s = frame_.samples[i];
      sg::io::LogObject& o = log_frame_.objects[i];
      o.p = s.position;
      o.q = s.orientation;
      o.closed = s.closed;
    }
    if (publisher_.publish_now(log_frame_) != sg::tools::PosePublisher::Sent::kSent) {
      say("DDS failure: " + publisher_.error());
      dds_failed_ = true;
      return false;
    }
    ++published_;
    return true;
  }

  Options o_;
  sg::bridge::Map map_;
  sg::tools::PosePublisher publisher_;
  Deframer deframer_;
  std::vector<char> read_buffer_;
  sg::bridge::BridgeFrame frame_;
  sg::io::LogFrame log_frame_;
  sg::bridge::TcpConnection connection_;
  std::mt19937_64 rng_;
  ReportLimiter limiter_;
  std::string state_ = "starting";
  Clock::time_point started_ = Clock::now();
  Clock::time_point next_status_;
  std::uint64_t frames_in_ = 0, published_ = 0, connections_ = 0, failed_attempts_ = 0;
  std::array<std::uint64_t, kSkipKinds> skipped_{};
  bool dds_failed_ = false;
};

}  // namespace

static int run_tool(int argc, char** argv) {
  Options options;
  options.publisher.tool = kTool;
  if (const std::optional<int> exit = parse_options(argc, argv, options)) return *exit;

  std::optional<sg::CellConfig> cell;
  if (options.config) {
    sg::Expected<sg::CellConfig> c = sg::load_cell_config(*options.config);
    if (!c) {
      std::cerr << kTool << ": " << c.error().message << '\n';
      return sg::cli::kExitBadInput;
    }
    cell = std::move(c.value());
  }
  sg::Expected<sg::bridge::Map> map = sg::bridge::load_map(options.map, cell ? &*cell : nullptr);
  if (!map) {
    std::cerr << kTool << ": " << map.error().message << '\n';
    return sg::cli::kExitBadInput;
  }

  sg::tools::install_stop_handlers();
  options.publisher.reader_wait = std::chrono::milliseconds(static_cast<long>(options.reader_wait_s * 1000));
  options.publisher.ack_wait = 300ms;  // a live stream: the last frame matters little, a quick stop more
  sg::Expected<sg::tools::PosePublisher> publisher = sg::tools::PosePublisher::create(options.publisher);
  if (!publisher) {
    std::cerr << kTool << ": " << publisher.error().message << '\n';
    return sg::cli::kExitFailure;
  }
  if (options.reader_wait_s > 0) publisher->wait_for_readers();
  Bridge bridge(std::move(options), std::move(map.value()), std::move(publisher.value()));
  return bridge.run();
}

int main(int argc, char** argv) { return sg::cli::guarded_main("sg-bridge-tcp", run_tool, argc, argv); }
