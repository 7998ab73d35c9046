// sg echo: prints the live scene graph of a cell — first the current graph
// (from the transient-local snapshot, as an `--at` record with its cycle),
// then one change record per event, in the formats of `sg eval` (docs/SEMANTICS.md "Commands").
// Events are numbered without gaps; on a gap it heals from the snapshot and
// prints the whole graph again.

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <variant>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/graph_subscriber.hpp"
#include "sg/number_text.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Prints the live scene graph of a cell as sgd publishes it: first the current
graph (text: a 't=...' line and one '(s, rel, o)' line per triplet; json:
{"t": ..., "cycle": ..., "triplets": [...]}), then one record per change
(text: 't=... + (s, rel, o)' / 't=... - (...)' lines; json: {"t": ...,
"cycle": ..., "added": [...], "removed": [...]}), as sg eval prints them.
Times are the pose sources', exactly (the graph topics carry them as ROS 2
builtin_interfaces/Time). It follows one run of sgd; a restarted sgd's graph
is followed once the old one is gone.
Exit status: 1 when no graph came within --timeout (it names the cells it
saw) or DDS failed; 2 on bad arguments or a DDS config Cyclone refuses.)";

struct Options {
  std::string cell = dds::kDefaultCell;
  io::Format format = io::Format::kText;
  std::optional<double> timeout;
  std::optional<std::filesystem::path> dds_config;
  std::vector<std::int64_t> at;  // sorted
  bool has_at = false;
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  std::string at_text;
  cli::CommandLine line("sg echo", kDescription);
  CLI::App& app = line.app();
  add_cell_option(app, o.cell);
  cli::add_format_option(app, o.format);
  const CLI::Option* at = cli::add_time_list_option(
      app, "--at", at_text,
      "instead of the changes, print the whole graph as it stood\n"
      "at each of these times of the pose source (seconds, as\n"
      "sg eval --at takes them), each once the stream has\n"
      "passed it; exit when all are printed (or at the timeout,\n"
      "with the last graph for the times not reached)");
  app.add_option("--timeout", o.timeout,
                 "exit when nothing arrived for S seconds (default: run\n"
                 "until SIGINT or SIGTERM)")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (at->count() > 0) {
    o.at = cli::parse_time_list(at_text).value();  // time_list() checked it
    std::sort(o.at.begin(), o.at.end());
    o.has_at = true;
  }
  return o;
}

// The graph as echo follows it, printed in a stable order: subjects in the
// order they were first seen, their attributes before their relations.
class LiveGraph {
 public:
  void reset(const std::vector<io::NamedTriplet>& all) {
    facts_.clear();
    apply(all, {});
  }
  void apply(const std::vector<io::NamedTriplet>& added, const std::vector<io::NamedTriplet>& removed) {
    for (const auto& t : removed) facts_.erase(t);
    for (const auto& t : added) {
      rank_of(t.subject);
      rank_of(t.relation);
      rank_of(t.object);
      facts_.insert(t);
    }
  }
  [[nodiscard]] std::vector<io::NamedTriplet> sorted() {
    std::vector<io::NamedTriplet> out(facts_.begin(), facts_.end());
    std::sort(out.begin(), out.end(), [&](const io::NamedTriplet& a, const io::NamedTriplet& b) {
      const auto key = [&](const io::NamedTriplet& t) {
        return std::tuple(rank_of(t.subject), t.subject != t.object, rank_of(t.relation), rank_of(t.object));
      };
      return key(a) < key(b);
    });
    return out;
  }

 private:
  std::size_t rank_of(const std::string& name) { return ranks_.emplace(name, ranks_.size()).first->second; }
  std::set<io::NamedTriplet> facts_;
  std::map<std::string, std::size_t> ranks_;
};

// Prints the records of the graph stream (sg/dds/graph_stream.hpp): the
// whole graph first (and again after a gap or for a new run of sgd), then
// each event's changes; with --at, the graph at each requested time.
class Echo {
 public:
  explicit Echo(const Options& o) : o_(o) {}

  // Prints what the records say. false: done (every --at time printed).
  bool print(const std::vector<dds::GraphFollower::Record>& records) {
    using Kind = dds::GraphFollower::Record::Kind;
    for (const auto& r : records) {
      if (r.kind == Kind::kGraph) {
        if (o_.has_at) {
          if (started_) print_until(r.stamp_ns);
          graph_.reset(r.triplets);
        } else {
          io::write_graph(std::cout, o_.format, r.stamp_ns, r.triplets, r.cycle);
        }
        started_ = true;
      } else if (o_.has_at) {
        print_until(r.stamp_ns);
        graph_.apply(r.added, r.removed);
      } else {
        io::write_changes(std::cout, o_.format, r.stamp_ns, r.cycle, r.added, r.removed);
      }
    }
    std::cout.flush();
    return !(o_.has_at && started_ && next_at_ == o_.at.size());
  }

  // With --at: the times the stream did not reach, with the last graph
  // (sgd publishes on change only: a quiet stream is a graph that holds).
  // Never a graph that did not come.
  void finish() {
    if (o_.has_at && started_) print_until(std::nullopt);
  }
  [[nodiscard]] bool started() const noexcept { return started_; }

 private:
  // With --at: the graph at every requested time the stream has now passed
  // (nullopt: every time left).
  void print_until(std::optional<std::int64_t> stamp_ns) {
    for (; next_at_ < o_.at.size() && (!stamp_ns || o_.at[next_at_] < *stamp_ns); ++next_at_) {
      io::write_graph(std::cout, o_.format, o_.at[next_at_], graph_.sorted());
    }
    std::cout.flush();
  }

  const Options& o_;
  bool started_ = false;
  LiveGraph graph_;
  std::size_t next_at_ = 0;
};

// Prints the cell's graph until stopped, --timeout or (with --at) every time printed.
int run(const Options& o) {
  bool bad_config = false;
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config, o.cell, &bad_config);
  if (!participant) {
    std::cerr << "sg echo: " << participant.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  Expected<dds::GraphSubscriber> subscriber = dds::GraphSubscriber::create(*participant);
  if (!subscriber) {
    std::cerr << "sg echo: " << subscriber.error().message << '\n';
    return cli::kExitFailure;
  }
  install_stop_handlers();
  Echo echo(o);
  // --timeout counts from the start too: with no sgd for the cell, or a
  // mistyped --cell, the tool ends and says so.
  auto last_record = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    const auto records = subscriber->poll(std::chrono::milliseconds(50));
    if (!records.empty()) last_record = std::chrono::steady_clock::now();
    if (!echo.print(records)) break;
    if (o.timeout && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_record).count() > *o.timeout) {
      break;
    }
  }
  echo.finish();
  if (!echo.started() && !stop_requested()) {
    std::cerr << "sg echo: no scene graph of cell " << o.cell << " came within " << number_text(*o.timeout) << " s";
    const std::vector<std::string> cells = participant->cells_seen(std::chrono::milliseconds(200));
    if (!cells.empty()) {
      std::string list;
      for (const std::string& c : cells) list += (list.empty() ? "" : ", ") + c;
      std::cerr << "; cells whose graph is in this DDS domain: " << list;
    } else {
      std::cerr << "; is sgd running for this cell, with the same --dds-config?";
    }
    std::cerr << '\n';
    return cli::kExitFailure;
  }
  if (!subscriber->follower().other_runs().empty()) {
    std::cerr << "sg echo: warning: another sgd published a graph of cell " << o.cell
              << " while the one followed ran; only the one followed was printed\n";
  }
  return cli::kExitOk;
}

}  // namespace

int echo_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
