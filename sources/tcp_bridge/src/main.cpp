// sg-bridge-tcp: a TCP client of a pose server (a PyRep/CoppeliaSim script,
// a robot controller) that streams frames of numbers; publishes each good
// frame as a PoseArray on rt/sg/<cell>/poses. Protocol, map, status and exit codes:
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
#include <utility>
#include <variant>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/number_text.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/bridge/frame.hpp"
#include "sg/bridge/map.hpp"
#include "sg/cell_config.hpp"
#include "tcp_client.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using sg::bridge::Deframer;
using sg::bridge::FrameErrorKind;
using sg::bridge::Framing;

constexpr const char* kTool = "sg-bridge-tcp";

constexpr const char* kDescription = R"(Connects as a TCP client to a server that streams frames of numbers (per
object x y z, rotations about x y z, and for grippers a state; docs/BRIDGE.md)
and publishes each good frame as poses of a cell on rt/sg/<cell>/poses (DDS),
as source sg_bridge_tcp, stamped with its time field read exactly to the
nanosecond (Unix epoch times too), or without one with the time since the
bridge started. Bad, oversized and truncated
frames are reported and skipped; a lost connection is retried with
exponential back-off. It connects only to the address given. A status line
on stderr every --status-interval seconds.
Exit status: 0 stopped by SIGINT or SIGTERM; 1 DDS failed; 2 a bad command
line, map, cell config or DDS config file (the message names file and line).)";

constexpr double kMaxSeconds = 86400;  // the longest time any option takes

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

// --connect HOST:PORT into `endpoint`, checked by parse_endpoint().
CLI::Option* add_connect_option(CLI::App& app, std::optional<sg::bridge::Endpoint>& endpoint) {
  static const CLI::Validator kEndpoint(
      [](const std::string& v) {
        std::string why;
        return sg::bridge::parse_endpoint(v, why) ? std::string() : "'" + v + "': " + why;
      },
      "HOST:PORT");
  return app
      .add_option_function<std::string>(
          "--connect",
          [&endpoint](const std::string& v) {
            std::string why;
            endpoint = sg::bridge::parse_endpoint(v, why);
          },
          "the server (IPv6: [ADDR]:PORT); required")
      ->check(kEndpoint)
      ->option_text("HOST:PORT");
}

// What is read, from where, and how it is framed.
void add_stream_options(CLI::App& app, Options& o) {
  add_connect_option(app, o.endpoint)->required();
  app.add_option("--map", o.map,
                 "what the numbers are: objects in frame order, types, Euler convention,\n"
                 "units, time field, gripper state; required")
      ->option_text("MAP.toml")
      ->required();
  sg::cli::add_choice_option(app, "--framing", o.framing, {{"newline", Framing::kNewline}, {"length", Framing::kLength}},
                             "newline (default): one frame a line; length: a 4-byte big-endian payload\n"
                             "length, then the payload");
  app.add_option_function<std::string>(
         "--max-frame-bytes", [&o](const std::string& v) { o.max_frame_bytes = sg::cli::parse_count(v); },
         "the largest payload taken (default: the map's max_frame_bytes, else\n"
         "65536); longer frames are skipped")
      ->check(sg::cli::count_in(16, sg::bridge::kMaxFrameBytesLimit))
      ->option_text("N");
  app.add_option("--config", o.config,
                 "check the map's types against this cell (default: no check here; sgd\n"
                 "refuses unknown types)")
      ->option_text("CELL.toml");
}

// Time-outs, back-off and status.
void add_timing_options(CLI::App& app, Options& o) {
  const auto seconds = [&app](const std::string& name, double& value, double lo, const std::string& help) {
    return app.add_option(name, value, help)->option_text("S")->check(sg::cli::number_in(lo, kMaxSeconds));
  };
  seconds("--timeout", o.timeout_s, 0,
          "no byte for S seconds means the connection is lost (default 5; 0: never);\n"
          "also the connect time-out");
  seconds("--retry-initial", o.retry_initial_s, 0.001, "the first wait before reconnecting (default 0.5)");
  seconds("--retry-max", o.retry_max_s, 0,
          "the longest wait (default 10); each failed attempt doubles the wait, a\n"
          "connection that delivered a good frame resets it")
      ->check(sg::cli::positive_number());
  app.add_option("--jitter", o.jitter,
                 "each wait times a random factor in [1-F, 1+F] (0 <= F < 1; default 0:\n"
                 "waits as stated)")
      ->option_text("F")
      ->check(sg::cli::number_in_half_open(0, 1));
  seconds("--status-interval", o.status_interval_s, 0,
          "a status line every S seconds (default 5; 0: only on changes of state)");
  seconds("--reader-wait", o.reader_wait_s, 0,
          "before connecting, wait up to S s for a subscriber of rt/sg/<cell>/poses\n"
          "(default 2)");
}

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  o.publisher.tool = kTool;
  sg::cli::CommandLine line(kTool, kDescription);
  CLI::App& app = line.app();
  add_stream_options(app, o);
  add_timing_options(app, o);
  sg::tools::add_source_option(app, o.publisher.source, "sg_bridge_tcp");
  sg::tools::add_cell_option(app, o.publisher.cell)
      ->description("the cell whose poses topic it writes (default: thesis_cell)");
  sg::tools::add_dds_config_option(app, o.publisher.dds_config)
      ->description("a Cyclone DDS config (e.g. config/dds/loopback.xml); default:\n"
                    "CYCLONEDDS_URI or Cyclone's own defaults");
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (o.retry_max_s < o.retry_initial_s) {
    return line.usage_error("--retry-max (" + sg::fixed_text(o.retry_max_s, 3) + " s) is below --retry-initial (" +
                            sg::fixed_text(o.retry_initial_s, 3) + " s)");
  }
  return o;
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
    say("publishing on " + publisher_.topic() + " as source " + publisher_.source() + " from " +
        o_.endpoint->str() + " (" +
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


// The map, checked against --config's cell if given; nullopt (reported).
std::optional<sg::bridge::Map> load_map(const Options& o) {
  std::optional<sg::CellConfig> cell;
  if (o.config) {
    sg::Expected<sg::CellConfig> c = sg::load_cell_config(*o.config);
    if (!c) {
      std::cerr << kTool << ": " << c.error().message << '\n';
      return std::nullopt;
    }
    cell = std::move(c.value());
  }
  sg::Expected<sg::bridge::Map> map = sg::bridge::load_map(o.map, cell ? &*cell : nullptr);
  if (!map) {
    std::cerr << kTool << ": " << map.error().message << '\n';
    return std::nullopt;
  }
  return std::move(map.value());
}

int run(Options o) {
  std::optional<sg::bridge::Map> map = load_map(o);
  if (!map) return sg::cli::kExitBadInput;
  sg::tools::install_stop_handlers();
  o.publisher.reader_wait = std::chrono::milliseconds(static_cast<long>(o.reader_wait_s * 1000));
  o.publisher.ack_wait = 300ms;  // a live stream: the last frame matters little, a quick stop more
  bool bad_config = false;
  sg::Expected<sg::tools::PosePublisher> publisher = sg::tools::PosePublisher::create(o.publisher, &bad_config);
  if (!publisher) {
    std::cerr << kTool << ": " << publisher.error().message << '\n';
    return bad_config ? sg::cli::kExitBadInput : sg::cli::kExitFailure;
  }
  if (o.reader_wait_s > 0) publisher->wait_for_readers();
  Bridge bridge(std::move(o), std::move(*map), std::move(publisher.value()));
  return bridge.run();
}

int run_tool(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::move(std::get<Options>(options)));
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sg-bridge-tcp", run_tool, argc, argv); }
