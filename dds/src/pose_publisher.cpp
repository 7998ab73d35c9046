#include "sg/dds/pose_publisher.hpp"

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cmath>
#include <iostream>

#include "sg/pose.hpp"

namespace sg::tools {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

void on_stop_signal(int) { g_stop.store(true, std::memory_order_relaxed); }

// A long pause (a replayed log may have a gap of minutes) is slept in slices,
// so a stop is seen within one slice even if the signal came just before the
// sleep began.
constexpr auto kSleepSlice = std::chrono::milliseconds(100);

constexpr auto kQuietDiscovery = std::chrono::milliseconds(250);
constexpr auto kSettleQuiet = std::chrono::milliseconds(150);
constexpr auto kSettleMax = std::chrono::milliseconds(1000);

double seconds(std::chrono::milliseconds d) { return std::chrono::duration<double>(d).count(); }

// Where a frame `delta_ns` after the first goes out, after the start, at
// `speed`: the delta is exact (integers, whatever the times' origin), only
// the division by the speed rounds, to the nanosecond. Capped at a century,
// so that no time point overflows.
std::chrono::steady_clock::duration pace(std::uint64_t delta_ns, double speed) {
  constexpr std::uint64_t kLongestNs = 100ULL * 36525 * 864 * 1'000'000'000;  // 100 years of 365.25 days
  const std::uint64_t capped = std::min(delta_ns, kLongestNs);
  const std::chrono::nanoseconds wait(
      speed == 1.0 ? static_cast<std::int64_t>(capped)
                   : std::llround(std::min(static_cast<double>(capped) / speed, static_cast<double>(kLongestNs))));
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(wait);
}

std::uint32_t matched_count(dds_entity_t writer) {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer, &st) != DDS_RETCODE_OK) return 0;
  return st.current_count;
}

}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  // No SA_RESTART: a blocking call returns EINTR and the loop sees the flag.
  // SA_RESETHAND: a second signal takes the default action (ends the tool).
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() noexcept { return g_stop.load(std::memory_order_relaxed); }

bool sleep_until(std::chrono::steady_clock::time_point deadline) {
  while (!stop_requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return true;
    // libstdc++'s steady_clock is CLOCK_MONOTONIC, so its epoch is the clock's.
    const auto wake = std::min(deadline, now + kSleepSlice);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wake.time_since_epoch()).count();
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc != 0 && rc != EINTR) return !stop_requested();
  }
  return false;
}

struct PosePublisher::Impl {
  PosePublisherOptions options;
  std::string topic;  // rt/sg/<cell>/poses, for the messages
  dds::Participant participant;
  dds_entity_t writer = 0;
  dds::PoseArrayMessage message;
  std::uint64_t sent = 0;
  bool started = false;
  std::int64_t t0_ns = 0;
  std::chrono::steady_clock::time_point start, last;
  double worst_lateness_s = 0;
  std::uint32_t readers = 0;
  double discovery_s = 0;
  std::string error;

  Impl(PosePublisherOptions o, dds::Participant p)
      : options(std::move(o)), topic(dds::topic_name(dds::Topic::kPoses, options.cell)), participant(std::move(p)) {}
};

Expected<PosePublisher> PosePublisher::create(PosePublisherOptions options, bool* bad_config) {
  if (options.source.empty()) {
    options.source = options.tool;
    std::replace_if(options.source.begin(), options.source.end(), [](char c) { return c == ' ' || c == '-'; }, '_');
  }
  // A name sgd would refuse makes every frame a refused one: say so at once.
  if (options.source.size() > kMaxIdLength || !printable_utf8(options.source)) {
    return Error{"the source name '" + options.source + "' is not printable UTF-8 of at most " +
                 std::to_string(kMaxIdLength) + " bytes"};
  }
  Expected<dds::Participant> participant = dds::Participant::create(options.dds_config, options.cell, bad_config);
  if (!participant) return Error{participant.error().message};
  auto impl = std::make_unique<Impl>(std::move(options), std::move(participant.value()));
  Expected<dds_entity_t> writer = impl->participant.writer(dds::Topic::kPoses, kRetransmitDepth);
  if (!writer) return Error{writer.error().message};
  impl->writer = *writer;
  return PosePublisher(std::move(impl));
}

PosePublisher::PosePublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PosePublisher::PosePublisher(PosePublisher&&) noexcept = default;
PosePublisher& PosePublisher::operator=(PosePublisher&&) noexcept = default;
PosePublisher::~PosePublisher() = default;

std::uint32_t PosePublisher::wait_for_readers() {
  Impl& m = *impl_;
  const std::string& who = m.options.tool;
  const auto wait_start = std::chrono::steady_clock::now();
  if (matched_count(m.writer) == 0) {
    // Discovery of a subscriber already running takes some 10-20 ms on
    // loopback: say that it waits only when the wait is a real one.
    const auto say_at = wait_start + kQuietDiscovery;
    bool said = false;
    const auto deadline = wait_start + m.options.reader_wait;
    while (matched_count(m.writer) == 0 && std::chrono::steady_clock::now() < deadline && !stop_requested()) {
      if (!said && std::chrono::steady_clock::now() >= say_at) {
        std::cerr << who << ": waiting up to " << seconds(m.options.reader_wait) << " s for a subscriber of "
                  << m.topic << "...\n";
        said = true;
      }
      sleep_until(std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(5)));
    }
    if (matched_count(m.writer) == 0) {
      if (!stop_requested()) {
        std::cerr << who << ": warning: no subscriber of " << m.topic << " after "
                  << seconds(m.options.reader_wait)
                  << " s; publishing anyway (is sgd or sg record running for this cell, with the same --dds-config?)\n";
      }
      m.readers = 0;
      return 0;
    }
  }
  m.discovery_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wait_start).count();
  // Every subscriber already running is found in the same round of
  // discovery, a few milliseconds apart; wait for the round to end so that a
  // second one (a recorder beside sgd) gets the first frame too.
  const auto settle_end = std::chrono::steady_clock::now() + kSettleMax;
  std::uint32_t count = matched_count(m.writer);
  auto quiet_since = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (now - quiet_since >= kSettleQuiet || now >= settle_end) break;
    sleep_until(now + std::chrono::milliseconds(5));
    const std::uint32_t c = matched_count(m.writer);
    if (c != count) {
      count = c;
      quiet_since = std::chrono::steady_clock::now();
    }
  }
  m.readers = count;
  return count;
}

PosePublisher::Sent PosePublisher::publish(const io::LogFrame& frame) {
  Impl& m = *impl_;
  if (!m.started) {
    m.started = true;
    m.t0_ns = frame.t_ns;
    m.start = std::chrono::steady_clock::now();
  }
  // As uint64: any two int64 times, without overflow (frame times do not
  // decrease: the precondition).
  const std::uint64_t delta_ns =
      frame.t_ns > m.t0_ns ? static_cast<std::uint64_t>(frame.t_ns) - static_cast<std::uint64_t>(m.t0_ns) : 0;
  const auto due = m.start + pace(delta_ns, m.options.speed);
  if (!sleep_until(due)) return Sent::kStopped;
  const Sent sent = write(frame);
  if (sent == Sent::kSent) {
    m.worst_lateness_s = std::max(m.worst_lateness_s, std::chrono::duration<double>(m.last - due).count());
  }
  return sent;
}

PosePublisher::Sent PosePublisher::publish_now(const io::LogFrame& frame) {
  Impl& m = *impl_;
  if (!m.started) {
    m.started = true;
    m.t0_ns = frame.t_ns;
    m.start = std::chrono::steady_clock::now();
  }
  return write(frame);
}

PosePublisher::Sent PosePublisher::write(const io::LogFrame& frame) {
  Impl& m = *impl_;
  if (const Expected<Ok> filled = m.message.fill(m.options.source, m.sent + 1, frame); !filled) {
    m.error = "cannot publish a frame: " + filled.error().message;
    return Sent::kFailed;
  }
  const dds_return_t rc = dds_write(m.writer, &m.message.sample());
  m.last = std::chrono::steady_clock::now();
  if (rc != DDS_RETCODE_OK) {
    m.error = "writing frame t=" + io::exact_seconds_text(frame.t_ns) + " to " + m.topic +
              " failed: " + dds_strretcode(rc);
    return Sent::kFailed;
  }
  ++m.sent;
  return Sent::kSent;
}

bool PosePublisher::finish() {
  Impl& m = *impl_;
  if (m.sent == 0) return true;
  const dds_return_t rc = dds_wait_for_acks(m.writer, DDS_MSECS(m.options.ack_wait.count()));
  if (rc == DDS_RETCODE_OK) return true;
  std::cerr << m.options.tool << ": warning: not every subscriber acknowledged the last frames within "
            << seconds(m.options.ack_wait) << " s (" << dds_strretcode(rc) << ")\n";
  return false;
}

std::uint64_t PosePublisher::frames_sent() const noexcept { return impl_->sent; }
double PosePublisher::worst_lateness_s() const noexcept { return impl_->worst_lateness_s; }
double PosePublisher::elapsed_s() const noexcept {
  return impl_->sent == 0 ? 0.0 : std::chrono::duration<double>(impl_->last - impl_->start).count();
}
std::uint32_t PosePublisher::matched_readers() const noexcept { return impl_->readers; }
double PosePublisher::discovery_s() const noexcept { return impl_->discovery_s; }
const std::string& PosePublisher::error() const noexcept { return impl_->error; }
const std::string& PosePublisher::topic() const noexcept { return impl_->topic; }
const std::string& PosePublisher::source() const noexcept { return impl_->options.source; }

}  // namespace sg::tools
