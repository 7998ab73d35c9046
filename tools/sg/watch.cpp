// sg watch: waits until a condition holds in a live cell. It asks sgd's
// check service (/sg/<cell>/check) first; if the condition does not hold
// yet, it registers it with the watch service (/sg/<cell>/watch) and
// follows the cell's conditions topic (rt/sg/<cell>/conditions) until the
// watch flips to true, then removes it (docs/DDS.md "Conditions and
// watches").

#include <unistd.h>

#include <array>
#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <variant>

#include "sg/dds/dds_edge.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/dds/service.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"txt(Waits until CONDITION (the condition language, docs/CONDITIONS.md) holds in
the live graph of CELL, as sgd answers it: first a check (/sg/<cell>/check);
if it does not hold, a watch (/sg/<cell>/watch) whose flips sgd publishes on
rt/sg/<cell>/conditions. When it holds, prints the event and the answer (the
bindings) and exits 0. At --timeout, prints why it does not hold (what is
missing, what is present that must not be) and exits 1.
  sg watch thesis_cell "on_top_of(cube_3, cube_2), open(gripper_1)" --timeout 30
Exit status: 0 it holds; 1 --timeout passed, no sgd serves the cell, the
watch list is full, or DDS failed; 2 bad arguments, a bad DDS config, or a
condition sgd cannot parse (said with its column and a caret).)txt";

struct Options {
  std::string cell;
  std::string condition;
  std::optional<double> timeout;
  std::optional<std::filesystem::path> dds_config;
};

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg watch", kDescription);
  CLI::App& app = line.app();
  app.add_option("CELL", o.cell, "the cell's name on DDS (sgd's --cell)")
      ->required()
      ->check([](const std::string& c) { return check_cell_name(c); });
  app.add_option("CONDITION", o.condition, "the condition, in quotes")->required();
  app.add_option("--timeout", o.timeout, "give up after S seconds (exit 1); default: wait until stopped")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

using Clock = std::chrono::steady_clock;

struct CheckResult {
  bool understood = false;
  std::string error;
  bool holds = false;
  std::uint64_t event_number = 0;
  std::string explanation;
};

class Watcher {
 public:
  Watcher(const Options& o, dds::ServiceClient check, dds::ServiceClient watch, dds_entity_t conditions)
      : o_(o), check_(std::move(check)), watch_(std::move(watch)), conditions_(conditions) {}

  // A check at `event` (0: the newest); nullopt when no reply came.
  std::optional<CheckResult> check(std::uint64_t event) {
    sg_msgs_srv_dds__Check_Request_ req{};
    req.condition_ = const_cast<char*>(o_.condition.c_str());
    req.event_number_ = event;
    const Expected<std::int64_t> seq = check_.send(req);
    if (!seq) return std::nullopt;
    std::optional<CheckResult> out;
    check_.take_reply<sg_msgs_srv_dds__Check_Response_>(
        *seq, std::chrono::seconds(5), [&](const sg_msgs_srv_dds__Check_Response_& r) {
          out = CheckResult{r.understood_, std::string(dds::text_of(r.error_)), r.holds_, r.event_number_,
                            std::string(dds::text_of(r.explanation_))};
        });
    return out;
  }

  // Adds (or removes) this tool's watch; the reply's error, or "" when accepted.
  std::optional<std::string> watch(bool add) {
    sg_msgs_srv_dds__Watch_Request_ req{};
    req.operation_ = add ? sg_msgs_srv_dds__Watch_Request_Constants_ADD_ : sg_msgs_srv_dds__Watch_Request_Constants_REMOVE_;
    dds::copy_string(req.name_, name_);
    req.condition_ = const_cast<char*>(o_.condition.c_str());
    const Expected<std::int64_t> seq = watch_.send(req);
    if (!seq) return std::nullopt;
    std::optional<std::string> out;
    watch_.take_reply<sg_msgs_srv_dds__Watch_Response_>(
        *seq, std::chrono::seconds(5), [&](const sg_msgs_srv_dds__Watch_Response_& r) {
          out = r.accepted_ ? std::string() : std::string(dds::text_of(r.error_));
        });
    return out;
  }

  // The event at which this tool's watch holds, once it does.
  std::optional<std::uint64_t> holds_now() {
    std::optional<std::uint64_t> at;
    dds::take_each<sg_msgs_msg_dds__Conditions_>(conditions_, [&](const sg_msgs_msg_dds__Conditions_& m) {
      for (std::uint32_t i = 0; i < m.watches_._length; ++i) {
        const sg_msgs_msg_dds__WatchState_& w = m.watches_._buffer[i];
        if (name_ == w.name_ && w.holds_) at = w.since_event_number_;
      }
    });
    return at;
  }

  void set_name(std::string name) { name_ = std::move(name); }
  [[nodiscard]] dds_entity_t conditions() const noexcept { return conditions_; }

 private:
  const Options& o_;
  dds::ServiceClient check_, watch_;
  dds_entity_t conditions_;
  std::string name_;
};

void print_holds(const Options& o, const CheckResult& r) {
  std::cout << o.condition << "\nevent " << r.event_number << ": " << r.explanation << '\n';
}

int run(const Options& o) {
  bool bad_config = false;
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config, o.cell, &bad_config);
  if (!participant) {
    std::cerr << "sg watch: " << participant.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  Expected<dds::ServiceClient> check = dds::ServiceClient::create(*participant, dds::Topic::kCheckRequest,
                                                                  dds::Topic::kCheckReply);
  Expected<dds::ServiceClient> watch = dds::ServiceClient::create(*participant, dds::Topic::kWatchRequest,
                                                                  dds::Topic::kWatchReply);
  Expected<dds_entity_t> conditions = participant->reader(dds::Topic::kConditions);
  for (const std::string* e : {check ? nullptr : &check.error().message, watch ? nullptr : &watch.error().message,
                               conditions ? nullptr : &conditions.error().message}) {
    if (e != nullptr) {
      std::cerr << "sg watch: " << *e << '\n';
      return cli::kExitFailure;
    }
  }
  install_stop_handlers();
  const auto start = Clock::now();
  const auto deadline = o.timeout ? start + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(*o.timeout))
                                  : Clock::time_point::max();
  const auto discovery = std::min(deadline, start + std::chrono::seconds(10));
  auto left = [](Clock::time_point until) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::max(until - Clock::now(), Clock::duration(0)));
  };
  if (!check->wait_for_service(left(discovery)) || !watch->wait_for_service(left(discovery))) {
    std::cerr << "sg watch: no sgd serves cell " << o.cell << " (no " << dds::ros_topic_name(dds::Topic::kCheckRequest, o.cell)
              << " service came within " << number_text(std::chrono::duration<double>(Clock::now() - start).count())
              << " s; is sgd running for this cell, with the same --dds-config?)\n";
    return cli::kExitFailure;
  }
  Watcher w(o, std::move(*check), std::move(*watch), *conditions);
  const std::optional<CheckResult> first = w.check(0);
  if (!first) {
    std::cerr << "sg watch: sgd did not answer the check within 5 s\n";
    return cli::kExitFailure;
  }
  if (!first->understood) {
    std::cerr << "sg watch: " << first->error << '\n';
    return first->error.rfind("sgd is busy", 0) == 0 ? cli::kExitFailure : cli::kExitBadInput;
  }
  if (first->holds) {
    print_holds(o, *first);
    return cli::kExitOk;
  }
  std::array<char, 256> host{};
  gethostname(host.data(), host.size() - 1);
  w.set_name("sg watch " + std::string(host.data()) + ":" + std::to_string(getpid()));
  if (const std::optional<std::string> error = w.watch(true); !error || !error->empty()) {
    std::cerr << "sg watch: sgd refused the watch: " << (error ? *error : "no reply within 5 s") << '\n';
    return cli::kExitFailure;
  }
  const dds::Waiter waiter(*participant, {w.conditions()});
  int exit = cli::kExitFailure;
  while (!stop_requested() && Clock::now() < deadline) {
    if (const std::optional<std::uint64_t> at = w.holds_now()) {
      const std::optional<CheckResult> r = w.check(*at);
      // The event may be gone from sgd's history by now: then the newest.
      const std::optional<CheckResult> shown = r && r->understood ? r : w.check(0);
      if (shown && shown->understood) print_holds(o, *shown);
      exit = cli::kExitOk;
      break;
    }
    waiter.wait(std::min<std::chrono::microseconds>(left(deadline), std::chrono::milliseconds(100)));
  }
  if (exit != cli::kExitOk) {
    const std::optional<CheckResult> r = w.check(0);
    std::cout << o.condition << '\n';
    if (r && r->understood) {
      std::cout << "event " << r->event_number << ": " << r->explanation << '\n';
    }
    std::cerr << "sg watch: " << (stop_requested() ? "stopped" : "timed out") << "; the condition did not hold\n";
  }
  w.watch(false);
  return exit;
}

}  // namespace

int watch_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
