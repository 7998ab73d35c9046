#include "cycle_loop.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <future>

#include "sg/io/time_text.hpp"

namespace sg::service {
namespace {

constexpr long kNsPerSecond = 1'000'000'000L;

void add_ns(timespec& t, long ns) noexcept {
  t.tv_nsec += ns;
  while (t.tv_nsec >= kNsPerSecond) {
    t.tv_nsec -= kNsPerSecond;
    ++t.tv_sec;
  }
}

long diff_ns(const timespec& a, const timespec& b) noexcept {  // a - b
  return (a.tv_sec - b.tv_sec) * kNsPerSecond + (a.tv_nsec - b.tv_nsec);
}

}  // namespace

CycleLoop::CycleLoop(SceneState& state, double period_s, std::size_t change_capacity)
    : state_(state),
      period_ns_(static_cast<long>(io::round_to_ns(period_s))),
      mailbox_(state.model().config().max_objects),
      changes_(change_capacity),
      compute_ns_(1 << 16),
      measure_requests_(kMeasureCapacity),
      measure_replies_(kMeasureCapacity) {}

CycleLoop::~CycleLoop() { stop(); }

Expected<rt::RealtimeReport> CycleLoop::start(const rt::RealtimeRequest& request) {
  stop_.store(false);
  std::promise<Expected<rt::RealtimeReport>> obtained;
  std::future<Expected<rt::RealtimeReport>> result = obtained.get_future();
  thread_ = std::thread([this, request, &obtained] {
    Expected<rt::RealtimeReport> report = rt::apply_realtime(request);  // start-up, on this thread
    const bool ok = report.has_value();
    obtained.set_value(std::move(report));
    if (ok) run();
  });
  Expected<rt::RealtimeReport> report = result.get();
  if (!report) thread_.join();
  return report;
}

void CycleLoop::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

bool CycleLoop::push(ChangeRecord::Kind kind, std::uint64_t cycle, std::int64_t stamp_ns, const Triplet& t) noexcept {
  ChangeRecord rec;
  rec.kind = kind;
  rec.cycle = cycle;
  rec.stamp_ns = stamp_ns;
  if (kind == ChangeRecord::kAdded || kind == ChangeRecord::kRemoved) {
    rec.relation = t.relation;
    rec.subject_appearance = state_.object(t.subject).appearance;
    rec.object_appearance = state_.object(t.object).appearance;
    rec.subject_type = state_.object(t.subject).type;
    rec.object_type = state_.object(t.object).type;
    copy_id(t.subject, rec.subject);
    copy_id(t.object, rec.object);
  }
  return changes_.push(rec);
}

void CycleLoop::emit(const StepResult& r, std::int64_t stamp_ns) noexcept {
  const TripletPool& pool = state_.triplets();
  if (reset_due_) {
    // The whole graph, if it fits now; else try again next cycle.
    if (changes_.free_slots() < std::size_t{pool.size()} + 2) return;
    push(ChangeRecord::kReset, r.cycle, stamp_ns, {});
    for (std::uint32_t i = 0; i < state_.slot_count(); ++i) {
      const ObjectIndex x(i);
      for (TripletSlot t = pool.first_as_subject(x); t.valid(); t = pool.next_as_subject(t)) {
        push(ChangeRecord::kAdded, r.cycle, stamp_ns, {pool.subject(t), pool.relation(t), pool.object(t)});
      }
    }
    push(ChangeRecord::kEndOfCycle, r.cycle, stamp_ns, {});
    reset_due_ = false;
    return;
  }
  if (!r.changed) return;
  if (changes_.free_slots() < r.added.size() + r.removed.size() + 1) {
    counters_.changes_dropped.fetch_add(1, std::memory_order_relaxed);
    reset_due_ = true;
    return;
  }
  for (const Triplet& t : r.added) push(ChangeRecord::kAdded, r.cycle, stamp_ns, t);
  for (const Triplet& t : r.removed) push(ChangeRecord::kRemoved, r.cycle, stamp_ns, t);
  push(ChangeRecord::kEndOfCycle, r.cycle, stamp_ns, {});
}

void CycleLoop::measure(std::uint64_t cycle) noexcept {
  MeasureRequest q;
  for (std::size_t n = 0; n < kMeasuresPerCycle && measure_replies_.free_slots() > 0 && measure_requests_.pop(q); ++n) {
    MeasureReply a;
    a.tag = q.tag;
    a.cycle = cycle;
    const std::optional<ObjectIndex> s = state_.find_object(q.subject.data());
    const std::optional<ObjectIndex> o = state_.find_object(q.object.data());
    a.measured = s && o && sg::measure(state_, q.relation, *s, *o, a.measures);
    measure_replies_.push(a);
  }
}

void CycleLoop::copy_id(ObjectIndex i, std::array<char, kMaxIdLength + 1>& out) const noexcept {
  const std::string_view id = state_.object_id(i);
  std::memcpy(out.data(), id.data(), std::min(id.size(), kMaxIdLength));
}

void CycleLoop::note_plugin_errors(const StepStats& stats) noexcept {
  counters_.plugin_errors.fetch_add(stats.plugin_errors, std::memory_order_relaxed);
  if (counters_.first_plugin_error_set.load(std::memory_order_relaxed)) return;
  CycleCounters::FirstPluginError& f = counters_.first_plugin_error;
  f.at = stats.first_plugin_error;
  copy_id(f.at.subject, f.subject);  // zeroed until now: written once
  copy_id(f.at.object, f.object);
  counters_.first_plugin_error_set.store(true, std::memory_order_release);
}

void CycleLoop::run() noexcept {
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!stop_.load(std::memory_order_relaxed)) {
    PoseFrame frame;
    if (mailbox_.take(frame)) {
      last_stamp_ns_ = frame.t_ns;
    } else {
      frame = PoseFrame{last_stamp_ns_, {}};
    }
    timespec begin{}, end{};
    clock_gettime(CLOCK_MONOTONIC, &begin);
    const StepResult r = step(state_, frame);
    measure(r.cycle);  // in the cycle's time: it is the cycle's work
    clock_gettime(CLOCK_MONOTONIC, &end);
    compute_ns_.push(static_cast<std::uint32_t>(std::min<long>(diff_ns(end, begin), UINT32_MAX)));

    counters_.cycles.fetch_add(1, std::memory_order_relaxed);
    if (const std::uint32_t refused = r.stats.rejected_total(); refused > 0) {
      counters_.input_errors.fetch_add(refused, std::memory_order_relaxed);
    }
    if (r.stats.pool_full > 0) counters_.pool_full.fetch_add(r.stats.pool_full, std::memory_order_relaxed);
    if (r.stats.plugin_errors > 0) note_plugin_errors(r.stats);
    counters_.objects.store(state_.object_count(), std::memory_order_relaxed);
    counters_.pool_used.store(state_.triplets().size(), std::memory_order_relaxed);
    emit(r, last_stamp_ns_);

    // Absolute deadlines; a missed period is counted and skipped, never
    // caught up in a burst.
    add_ns(next, period_ns_);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    const long late = diff_ns(now, next);
    if (late > 0) {
      const long missed = late / period_ns_ + 1;
      counters_.overruns.fetch_add(static_cast<std::uint64_t>(missed), std::memory_order_relaxed);
      add_ns(next, missed * period_ns_);
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
}

}  // namespace sg::service
