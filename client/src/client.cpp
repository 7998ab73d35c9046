// sg::Client over sg::dds (docs/CLIENT.md): the service clients of
// dds/service.hpp, the cell's conditions topic.

#include "sg/client.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "sg/dds/dds_edge.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/service.hpp"

namespace sg {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::seconds kReplyTimeout(5);
constexpr std::size_t kArgLength = 64;  // string<=63 in Check.srv

Clock::time_point deadline_after(std::chrono::milliseconds timeout) {
  const auto now = Clock::now();
  if (timeout >= std::chrono::duration_cast<std::chrono::milliseconds>(Clock::time_point::max() - now)) {
    return Clock::time_point::max();
  }
  return now + std::max(timeout, std::chrono::milliseconds(0));
}

std::chrono::milliseconds left_until(Clock::time_point deadline) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::max(deadline - Clock::now(), Clock::duration(0)));
}

template <typename Seq>
std::vector<std::string> strings_of(const Seq& s) {
  std::vector<std::string> out;
  out.reserve(s._length);
  for (std::uint32_t i = 0; i < s._length; ++i) out.emplace_back(dds::text_of(s._buffer[i]));
  return out;
}

Answer copy_answer(const sg_msgs_srv_dds__Check_Response_& r) {
  Answer a;
  a.understood = r.understood_;
  a.error = dds::text_of(r.error_);
  a.holds = r.holds_;
  a.event_number = r.event_number_;
  a.oldest_event_number = r.oldest_event_number_;
  a.newest_event_number = r.newest_event_number_;
  a.variables = strings_of(r.variables_);
  for (std::uint32_t i = 0; i < r.bindings_._length; ++i) a.bindings.push_back(strings_of(r.bindings_._buffer[i].values_));
  a.binding_count = r.binding_count_;
  a.nearest = strings_of(r.nearest_);
  for (std::uint32_t i = 0; i < r.literals_._length; ++i) {
    a.literals.push_back({std::string(dds::text_of(r.literals_._buffer[i].text_)), r.literals_._buffer[i].holds_});
  }
  a.missing = strings_of(r.missing_);
  a.present = strings_of(r.present_);
  a.warnings = strings_of(r.warnings_);
  for (std::uint32_t i = 0; i < r.reasons_._length; ++i) {
    const auto& x = r.reasons_._buffer[i];
    a.reasons.push_back({std::string(dds::text_of(x.atom_)), x.must_hold_, std::string(dds::text_of(x.why_))});
  }
  a.explanation = dds::text_of(r.explanation_);
  return a;
}

std::string process_tag() {
  std::array<char, 256> host{};
  gethostname(host.data(), host.size() - 1);
  static std::atomic<unsigned> clients{0};
  return std::string(host.data()) + ":" + std::to_string(getpid()) + ":" + std::to_string(++clients);
}

}  // namespace

struct Client::Impl {
  struct Watch {
    bool holds = false;
    std::uint64_t since = 0;
    std::optional<std::uint64_t> held_at;  // wait_for's: the first event it held at
    Callback callback;                     // on_change's
  };
  struct Call {
    Callback callback;
    bool holds;
    std::uint64_t event;
  };

  Impl(const std::string& cell, const std::optional<std::filesystem::path>& config)
      : participant(make_participant(cell, config)),
        check(make_service(participant, dds::Topic::kCheckRequest, dds::Topic::kCheckReply)),
        watch(make_service(participant, dds::Topic::kWatchRequest, dds::Topic::kWatchReply)),
        tag(process_tag()) {
    // Every message, not the newest only: a watch may flip and flip back.
    Expected<dds_entity_t> r = participant.reader(dds::Topic::kConditions, 256);
    if (!r) throw ClientError(r.error().message);
    conditions = *r;
  }

  static dds::Participant make_participant(const std::string& cell, const std::optional<std::filesystem::path>& config) {
    if (const std::string problem = tools::check_cell_name(cell); !problem.empty()) throw ClientError(problem, false);
    bool bad_config = false;
    Expected<dds::Participant> p = dds::Participant::create(config, cell, &bad_config);
    if (!p) throw ClientError(p.error().message, bad_config);
    return std::move(*p);
  }
  static dds::ServiceClient make_service(const dds::Participant& p, dds::Topic request, dds::Topic reply) {
    Expected<dds::ServiceClient> s = dds::ServiceClient::create(p, request, reply);
    if (!s) throw ClientError(s.error().message);
    return std::move(*s);
  }

  Answer ask(const std::string& condition, const std::string& action, const std::vector<std::string>& args, bool post,
             std::uint64_t event) {
    sg_msgs_srv_dds__Check_Request_ req{};
    req.condition_ = const_cast<char*>(condition.c_str());
    dds::copy_string(req.action_, action);
    std::vector<std::array<char, kArgLength>> a(args.size());
    for (std::size_t i = 0; i < args.size(); ++i) {
      if (args[i].size() >= kArgLength) {
        Answer bad;
        bad.error = "argument " + std::to_string(i + 1) + " of " + action + " is longer than 63 bytes";
        return bad;
      }
      std::memcpy(a[i].data(), args[i].data(), args[i].size());
    }
    req.args_ = {static_cast<std::uint32_t>(a.size()), static_cast<std::uint32_t>(a.size()),
                 reinterpret_cast<char(*)[kArgLength]>(a.data()), false};
    req.post_ = post;
    req.event_number_ = event;
    const std::lock_guard lock(check_mutex);
    const Expected<std::int64_t> seq = check.send(req);
    if (!seq) throw ClientError(seq.error().message);
    std::optional<Answer> out;
    check.take_reply<sg_msgs_srv_dds__Check_Response_>(
        *seq, kReplyTimeout, [&](const sg_msgs_srv_dds__Check_Response_& r) { out = copy_answer(r); });
    if (!out) throw ClientError("sgd did not answer the check within 5 s");
    return *out;
  }

  // The watch service's reply: accepted (or the error), holds.
  std::pair<std::string, bool> request_watch(bool add, const std::string& name, const std::string& condition) {
    sg_msgs_srv_dds__Watch_Request_ req{};
    req.operation_ = add ? sg_msgs_srv_dds__Watch_Request_Constants_ADD_ : sg_msgs_srv_dds__Watch_Request_Constants_REMOVE_;
    dds::copy_string(req.name_, name);
    req.condition_ = const_cast<char*>(condition.c_str());
    const std::lock_guard lock(watch_mutex);
    const Expected<std::int64_t> seq = watch.send(req);
    if (!seq) throw ClientError(seq.error().message);
    std::optional<std::pair<std::string, bool>> out;
    watch.take_reply<sg_msgs_srv_dds__Watch_Response_>(
        *seq, kReplyTimeout, [&](const sg_msgs_srv_dds__Watch_Response_& r) {
          out.emplace(r.accepted_ ? std::string() : std::string(dds::text_of(r.error_)), r.holds_);
        });
    if (!out) throw ClientError("sgd did not answer the watch request within 5 s");
    return *out;
  }

  void add_watch(const std::string& name, const std::string& condition, Callback callback) {
    {
      // Registered first, so that no message about it is taken unseen.
      const std::lock_guard lock(state_mutex);
      if (watches.count(name) != 0) throw ClientError("this client has a watch named '" + name + "' already");
      watches[name] = Watch{false, 0, std::nullopt, std::move(callback)};
    }
    std::pair<std::string, bool> reply;
    try {
      reply = request_watch(true, name, condition);
    } catch (...) {
      forget(name);
      throw;
    }
    if (!reply.first.empty()) {
      forget(name);
      throw ClientError("sgd refused the watch: " + reply.first);
    }
    const std::lock_guard lock(state_mutex);
    Watch& w = watches[name];
    if (w.since == 0) w.holds = reply.second;  // unless a message said otherwise already
    if (reply.second && !w.callback && !w.held_at) w.held_at = 0;
  }

  void forget(const std::string& name) {
    const std::lock_guard lock(state_mutex);
    watches.erase(name);
  }

  // Takes the conditions messages that came; queues the callbacks to call.
  void take_conditions() {
    const std::lock_guard lock(state_mutex);
    dds::take_each<sg_msgs_msg_dds__Conditions_>(conditions, [&](const sg_msgs_msg_dds__Conditions_& m) {
      for (std::uint32_t i = 0; i < m.watches_._length; ++i) {
        const sg_msgs_msg_dds__WatchState_& s = m.watches_._buffer[i];
        const auto it = watches.find(std::string(dds::text_of(s.name_)));
        if (it == watches.end()) continue;
        Watch& w = it->second;
        if (s.holds_ && !w.held_at) w.held_at = s.since_event_number_;
        const bool changed = s.holds_ != w.holds;
        w.holds = s.holds_;
        w.since = s.since_event_number_;
        if (changed && w.callback) pending.push_back({w.callback, s.holds_, s.since_event_number_});
      }
    });
  }

  dds::Participant participant;
  dds::ServiceClient check, watch;
  dds_entity_t conditions = 0;
  std::string tag;
  std::atomic<unsigned> waits{0};
  std::mutex check_mutex, watch_mutex, state_mutex;
  std::map<std::string, Watch> watches;
  std::vector<Call> pending;
};

Client::Client(const std::string& cell, const std::optional<std::filesystem::path>& dds_config)
    : impl_(std::make_unique<Impl>(cell, dds_config)) {}

Client::~Client() {
  std::vector<std::string> names;
  {
    const std::lock_guard lock(impl_->state_mutex);
    for (const auto& [name, w] : impl_->watches) names.push_back(name);
  }
  for (const std::string& name : names) {
    try {
      impl_->request_watch(false, name, "");
    } catch (const ClientError&) {
      // sgd removes a gone client's watches itself.
    }
  }
}

const std::string& Client::cell() const noexcept { return impl_->participant.cell(); }

bool Client::wait_for_service(std::chrono::milliseconds timeout) {
  const auto deadline = deadline_after(timeout);
  return impl_->check.wait_for_service(left_until(deadline)) && impl_->watch.wait_for_service(left_until(deadline));
}

Answer Client::check(const std::string& condition, std::uint64_t event) {
  return impl_->ask(condition, "", {}, false, event);
}

Answer Client::check_action(const std::string& action, const std::vector<std::string>& args, bool post,
                            std::uint64_t event) {
  return impl_->ask("", action, args, post, event);
}

Answer Client::wait_for(const std::string& condition, std::chrono::milliseconds timeout, const KeepWaiting& keep_waiting) {
  const auto deadline = deadline_after(timeout);
  Answer first = check(condition);
  if (!first.understood || first.holds) return first;
  const std::string name = "sg client " + impl_->tag + " wait " + std::to_string(++impl_->waits);
  impl_->add_watch(name, condition, {});
  const dds::Waiter waiter(impl_->participant, {impl_->conditions});
  std::optional<std::uint64_t> at;
  while (true) {
    impl_->take_conditions();
    {
      const std::lock_guard lock(impl_->state_mutex);
      at = impl_->watches[name].held_at;
    }
    if (at || Clock::now() >= deadline || (keep_waiting && !keep_waiting())) break;
    waiter.wait(std::min<std::chrono::microseconds>(left_until(deadline), std::chrono::milliseconds(100)));
  }
  try {
    impl_->request_watch(false, name, "");
  } catch (const ClientError&) {
    // Gone with this client at the latest.
  }
  impl_->forget(name);
  if (at) {
    // At the event it came to hold; that may be gone from sgd's history by
    // now (or 0: it held when added): then the newest.
    if (*at != 0) {
      Answer r = check(condition, *at);
      if (r.understood && r.holds) return r;
    }
    // The newest answer's details, but it did hold within the timeout.
    Answer r = check(condition);
    if (r.understood) r.holds = true;
    return r;
  }
  return check(condition);
}

Answer Client::wait_for_action(const std::string& action, const std::vector<std::string>& args, bool post,
                               std::chrono::milliseconds timeout, std::optional<std::uint64_t> from_event) {
  const auto deadline = deadline_after(timeout);
  Answer newest = check_action(action, args, post);
  if (!newest.understood) return newest;
  std::uint64_t next = from_event ? std::max(*from_event, newest.oldest_event_number) : newest.event_number;
  while (true) {
    for (; next <= newest.newest_event_number; ++next) {
      Answer r = next == newest.event_number ? newest : check_action(action, args, post, next);
      if (r.understood && r.holds) return r;
    }
    if (Clock::now() >= deadline) return newest;
    std::this_thread::sleep_for(std::min(left_until(deadline), std::chrono::milliseconds(20)));
    newest = check_action(action, args, post);
    if (!newest.understood) return newest;
    next = std::max(next, newest.oldest_event_number);
  }
}

bool Client::on_change(const std::string& name, const std::string& condition, Callback callback) {
  if (!callback) throw ClientError("on_change('" + name + "'): no callback");
  impl_->add_watch(name, condition, std::move(callback));
  const std::lock_guard lock(impl_->state_mutex);
  return impl_->watches[name].holds;
}

bool Client::remove_watch(const std::string& name) {
  {
    const std::lock_guard lock(impl_->state_mutex);
    if (impl_->watches.erase(name) == 0) return false;
  }
  return impl_->request_watch(false, name, "").first.empty();
}

std::size_t Client::poll(std::chrono::milliseconds timeout) {
  const auto deadline = deadline_after(timeout);
  const dds::Waiter waiter(impl_->participant, {impl_->conditions});
  std::vector<Impl::Call> calls;
  while (true) {
    impl_->take_conditions();
    {
      const std::lock_guard lock(impl_->state_mutex);
      calls.swap(impl_->pending);
    }
    if (!calls.empty() || Clock::now() >= deadline) break;
    waiter.wait(std::min<std::chrono::microseconds>(left_until(deadline), std::chrono::milliseconds(100)));
  }
  for (std::size_t i = 0; i < calls.size(); ++i) {
    try {
      calls[i].callback(calls[i].holds, calls[i].event);
    } catch (...) {
      // The caller gets the exception; the flips not called back yet wait
      // for the next poll(), in order: none is lost.
      const std::lock_guard lock(impl_->state_mutex);
      impl_->pending.insert(impl_->pending.begin(), calls.begin() + static_cast<std::ptrdiff_t>(i) + 1, calls.end());
      throw;
    }
  }
  return calls.size();
}

}  // namespace sg
