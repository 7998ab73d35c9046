// The cycle thread of sgd: the engine's step() at the cell's period, with
// absolute deadlines, between two lock-free structures — the pose mailbox in,
// the change queue out. Nothing here allocates, locks, or calls DDS after
// start-up. The I/O thread reads the counters and drains the queues.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "sg/cell_model.hpp"
#include "sg/explain.hpp"
#include "sg/rt/pose_mailbox.hpp"
#include "sg/rt/realtime.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace sg::service {

// One entry of the change queue. A cycle's changes are pushed whole or not
// at all, closed by kEndOfCycle; after a drop, the next cycle with room
// pushes kReset and the whole graph, so the reader converges. A triplet
// carries its objects' ids, copied on the cycle thread: by the time the I/O
// thread reads the record, an object that left may have given its slot to
// another.
struct ChangeRecord {
  enum Kind : std::uint8_t { kAdded, kRemoved, kEndOfCycle, kReset };
  Kind kind = kEndOfCycle;
  std::uint64_t cycle = 0;
  std::int64_t stamp_ns = 0;  // the newest pose's time in this cycle (the source's clock), exactly
  RelationId relation{};
  std::uint64_t subject_appearance = 0, object_appearance = 0;  // ObjectSlot::appearance: the stable order
  TypeId subject_type{}, object_type{};  // the objects' types (the condition graph's, condition_service.hpp)
  std::array<char, kMaxIdLength + 1> subject{};  // NUL-terminated
  std::array<char, kMaxIdLength + 1> object{};
};

// The reasons of a failed check (docs/DDS.md "Reasons, measured on the
// cycle thread"): the I/O thread asks
// for an atom's measures, the cycle thread measures it after its step with
// the plugin's explain (sg::measure: real-time, into this record) and
// answers; the I/O thread puts the measures into words.
struct MeasureRequest {
  std::uint64_t tag = 0;
  RelationId relation{};
  std::array<char, kMaxIdLength + 1> subject{};  // NUL-terminated
  std::array<char, kMaxIdLength + 1> object{};   // == subject for an attribute
};
struct MeasureReply {
  std::uint64_t tag = 0;
  std::uint64_t cycle = 0;  // the cycle whose state was measured
  // false: an object is not in the cell now, or the plugin cannot explain
  // (sg::measure's cases).
  bool measured = false;
  Measured measures;
};
// Measures taken per cycle at most: the bound on what the reasons add to a
// cycle (each is one plugin call, evaluate's twin).
inline constexpr std::size_t kMeasuresPerCycle = 8;
inline constexpr std::size_t kMeasureCapacity = 64;  // requests (and replies) in flight

struct CycleCounters {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> overruns{0};       // periods missed (skipped, never caught up)
  std::atomic<std::uint64_t> input_errors{0};   // samples step() refused
  std::atomic<std::uint64_t> pool_full{0};
  std::atomic<std::uint64_t> changes_dropped{0};// cycles whose changes did not fit the queue
  std::atomic<std::uint32_t> objects{0};
  std::atomic<std::uint32_t> pool_used{0};
  std::atomic<std::uint64_t> plugin_errors{0};  // evaluate calls that returned a negative status
  // The run's first plugin error: written once by the cycle thread (ids
  // copied as the change records copy them), then first_plugin_error_set is released; the
  // I/O thread reads it after an acquire that sees true.
  struct FirstPluginError {
    PluginErrorAt at;
    std::array<char, kMaxIdLength + 1> subject{};  // NUL-terminated
    std::array<char, kMaxIdLength + 1> object{};
  } first_plugin_error;
  std::atomic<bool> first_plugin_error_set{false};
};

class CycleLoop {
 public:
  // Start-up: sizes the queues (allocates).
  CycleLoop(SceneState& state, double period_s, std::size_t change_capacity);
  ~CycleLoop();
  CycleLoop(const CycleLoop&) = delete;
  CycleLoop& operator=(const CycleLoop&) = delete;

  // Starts the cycle thread, which first applies `rt` to itself. Returns what
  // it obtained, or the error of a `require` policy (the thread then ends).
  Expected<rt::RealtimeReport> start(const rt::RealtimeRequest& rt);
  void stop();  // returns when the thread has ended

  rt::PoseMailbox& mailbox() noexcept { return mailbox_; }
  rt::SpscRing<ChangeRecord>& changes() noexcept { return changes_; }
  rt::SpscRing<std::uint32_t>& compute_ns() noexcept { return compute_ns_; }
  rt::SpscRing<MeasureRequest>& measure_requests() noexcept { return measure_requests_; }
  rt::SpscRing<MeasureReply>& measure_replies() noexcept { return measure_replies_; }
  [[nodiscard]] double period_s() const noexcept { return static_cast<double>(period_ns_) * 1e-9; }
  const CycleCounters& counters() const noexcept { return counters_; }

 private:
  void run() noexcept;  // REAL-TIME: the cycle thread's body
  void emit(const StepResult& r, std::int64_t stamp_ns) noexcept;
  bool push(ChangeRecord::Kind kind, std::uint64_t cycle, std::int64_t stamp_ns, const Triplet& t) noexcept;
  void measure(std::uint64_t cycle) noexcept;
  void note_plugin_errors(const StepStats& stats) noexcept;
  // Object i's id into a record's fixed, zeroed array (REAL-TIME: a copy).
  void copy_id(ObjectIndex i, std::array<char, kMaxIdLength + 1>& out) const noexcept;

  SceneState& state_;
  long period_ns_;
  rt::PoseMailbox mailbox_;
  rt::SpscRing<ChangeRecord> changes_;
  rt::SpscRing<std::uint32_t> compute_ns_;
  rt::SpscRing<MeasureRequest> measure_requests_;
  rt::SpscRing<MeasureReply> measure_replies_;
  CycleCounters counters_;
  std::atomic<bool> stop_{false};
  bool reset_due_ = false;
  std::int64_t last_stamp_ns_ = 0;
  std::thread thread_;
};

}  // namespace sg::service
