// Publishing a pose stream over DDS at its own pace (sg-sim --publish,
// sg replay), and what the live tools share: stopping on SIGINT/SIGTERM,
// absolute sleeps, checking a --cell name. Not real-time code: a tool's main
// thread, never a cycle thread (Cyclone may allocate and block).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "sg/dds/dds_edge.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/expected.hpp"

namespace sg::tools {

// From the call on, SIGINT and SIGTERM set a flag instead of ending the
// process, so that a tool flushes its output and leaves DDS cleanly. A
// second signal of either kind ends the process at once (the default
// action), for a tool stuck in a call that does not return.
void install_stop_handlers();
[[nodiscard]] bool stop_requested() noexcept;

// Sleeps until `deadline` on the steady clock (CLOCK_MONOTONIC, absolute:
// a late wake-up does not shift later deadlines). Returns false, early, if
// a stop was requested.
bool sleep_until(std::chrono::steady_clock::time_point deadline);


struct PosePublisherOptions {
  std::string tool;                                 // "sg-sim", "sg replay": prefixes every message
  // The source_ of every sample, as sgd counts and checks it: printable
  // UTF-8, at most 63 bytes. Empty: the tool's name with '_' for ' ' and
  // '-' ("sg replay" -> "sg_replay", "sg-sim" -> "sg_sim").
  std::string source;
  std::string cell = dds::kDefaultCell;             // whose poses topic it writes (rt/sg/<cell>/poses)
  double speed = 1.0;                               // > 0: the stream runs this many times faster
  std::optional<std::filesystem::path> dds_config;  // nullopt: CYCLONEDDS_URI or Cyclone's defaults
  std::chrono::milliseconds reader_wait{10000};     // the longest wait for a first matched reader
  std::chrono::milliseconds ack_wait{2000};         // the longest wait for acknowledgements at the end
};

// One writer of the cell's poses topic, rt/sg/<cell>/poses (reliable,
// volatile), and the clock that paces it.
//   - publish(): frame k goes out at start + (t_k - t_0) / speed on the
//     steady clock, where start is the moment of the first publish(); the
//     difference is taken in integer nanoseconds, exact from any origin.
//     Frames are never skipped and never bunched to catch up beyond what
//     lateness forces; each sample has options.source, the next sequence
//     number (1, 2, ...), stamp = the frame's t_ns, exactly (dds::to_stamp),
//     and the frame's removals.
//   - The writer keeps kRetransmitDepth unacknowledged samples, whatever
//     depth the topic's QoS gives: a reader that matched a moment after the
//     writer did — discovery is not symmetric — still gets the first frames
//     retransmitted.
class PosePublisher {
 public:
  static constexpr std::int32_t kRetransmitDepth = 1024;

  // Creates the participant of options.cell and the writer. Fails with a
  // message naming the DDS config when there is one, or when options.source
  // is longer than 63 bytes (sgd would refuse every frame).
  // `bad_config` as dds::Participant::create says it.
  static Expected<PosePublisher> create(PosePublisherOptions options, bool* bad_config = nullptr);

  PosePublisher(PosePublisher&&) noexcept;
  PosePublisher& operator=(PosePublisher&&) noexcept;
  ~PosePublisher();

  // Waits up to options.reader_wait for a matched reader, saying on stderr
  // that it waits (once 250 ms passed without one: finding a subscriber
  // that already runs takes less), so that a just-started subscriber does
  // not miss the first frames; then lets discovery settle (until no new
  // reader matched for 150 ms, at most 1 s), so that every subscriber
  // already running is matched, not only the first one found. Returns the
  // number of matched readers (0: none came; a warning was printed and the
  // caller goes on).
  std::uint32_t wait_for_readers();

  enum class Sent { kSent, kStopped, kFailed };
  // Waits for the frame's time, then writes it. kStopped: a stop was
  // requested while waiting (nothing written); kFailed: Cyclone refused the
  // write, or the frame's time does not fit the stamp (error() says why;
  // dds::stamp_range_problem() checks a time beforehand). Precondition:
  // frame times do not decrease.
  Sent publish(const io::LogFrame& frame);

  // Writes the frame at once, unpaced: for a live source (sg-bridge-tcp)
  // whose frames come at their own time. Same sequence numbers and stamp
  // (= frame.t_ns) as publish(); never kStopped. Mixing the two on one
  // publisher is allowed but pointless. worst_lateness_s() stays 0 for
  // these frames; elapsed_s() counts from the first frame either way.
  Sent publish_now(const io::LogFrame& frame);

  // Waits (up to options.ack_wait) until every matched reliable reader has
  // acknowledged every sample, so that deleting the participant loses
  // nothing. Returns false on time-out (a warning was printed).
  bool finish();

  [[nodiscard]] std::uint64_t frames_sent() const noexcept;
  // The latest a frame went out after its time, seconds.
  [[nodiscard]] double worst_lateness_s() const noexcept;
  // Wall-clock seconds from the first frame to the last.
  [[nodiscard]] double elapsed_s() const noexcept;
  [[nodiscard]] std::uint32_t matched_readers() const noexcept;
  // How long wait_for_readers() waited for the first match, seconds.
  [[nodiscard]] double discovery_s() const noexcept;
  [[nodiscard]] const std::string& error() const noexcept;
  // What the summaries name: rt/sg/<cell>/poses, and the source's name
  // (options.source, or the one made from the tool's).
  [[nodiscard]] const std::string& topic() const noexcept;
  [[nodiscard]] const std::string& source() const noexcept;

 private:
  struct Impl;
  explicit PosePublisher(std::unique_ptr<Impl> impl);
  Sent write(const io::LogFrame& frame);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::tools
