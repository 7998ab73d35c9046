// sg echo: prints the live scene graph of a cell — first the current graph
// (from the transient-local snapshot, as an `--at` record with its cycle),
// then one change record per event, in the formats of `sg eval` (docs/SEMANTICS.md "Commands").
// Events are numbered without gaps; on a gap it heals from the snapshot and
// prints the whole graph again.

#include <chrono>
#include <iostream>
#include <optional>
#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include "sg/io/cli.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/suggest.hpp"

namespace sg::tools {
namespace {

constexpr const char* kUsage = R"(usage: sg echo [--cell NAME] [--format text|json] [--at T1,T2,...] [--timeout S]
               [--dds-config FILE.xml]

Prints the live scene graph of a cell as sgd publishes it: first the current
graph (text: a 't=...' line and one '(s, rel, o)' line per triplet; json:
{"t": ..., "cycle": ..., "triplets": [...]}), then one record per change
(text: 't=... + (s, rel, o)' / 't=... - (...)' lines; json: {"t": ...,
"cycle": ..., "added": [...], "removed": [...]}), as sg eval prints them.
Times are the pose source's, as the graph topics carry them (seconds as
doubles): to the microsecond.

  --cell NAME         the cell; default: thesis_cell
  --format text|json  default: text
  --at T1,T2,...      instead of the changes, print the whole graph as it stood
                      at each of these times of the pose source (seconds, as
                      sg eval --at takes them), each once the stream has
                      passed it; exit
                      when all are printed (or at the timeout, with the last
                      graph for the times not reached)
  --timeout S         exit when nothing arrived for S seconds (default: run
                      until SIGINT or SIGTERM)
  --dds-config XML    a Cyclone DDS config; default: CYCLONEDDS_URI or Cyclone's own
)";

struct Event {
  std::uint64_t run_id = 0;
  std::uint64_t cycle = 0;
  std::int64_t stamp_ns = 0;  // dds::graph_stamp_ns()
  std::vector<io::NamedTriplet> added, removed;
};

struct Snapshot {
  std::uint64_t run_id = 0;
  std::uint64_t cycle = 0;
  std::uint64_t event_number = 0;
  std::int64_t stamp_ns = 0;
  std::vector<io::NamedTriplet> triplets;
};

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

int usage_error(const std::string& m) {
  std::cerr << "sg echo: " << m << "\n(run 'sg echo --help' for the options)\n";
  return cli::kExitBadInput;
}

}  // namespace

int echo_main(int argc, char** argv) {
  std::string cell = "thesis_cell";
  io::Format format = io::Format::kText;
  std::optional<double> timeout;
  std::optional<std::filesystem::path> dds_config;
  std::vector<std::int64_t> at;
  bool has_at = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return cli::kExitOk;
    }
    if (i + 1 >= argc) return usage_error(std::string(a) + " needs a value");
    const std::string v = argv[++i];
    if (a == "--cell") {
      if (const std::string why = check_cell_name(v); !why.empty()) return usage_error(why);
      cell = v;
    } else if (a == "--format") {
      if (v != "text" && v != "json") return usage_error("--format is text or json, not '" + v + "'");
      format = v == "json" ? io::Format::kJson : io::Format::kText;
    } else if (a == "--timeout") {
      timeout = cli::parse_number(v);
      if (!timeout || *timeout <= 0) return usage_error("--timeout needs a positive number of seconds");
    } else if (a == "--dds-config") {
      if (const std::string why = check_dds_config(v); !why.empty()) return usage_error(why);
      dds_config = v;
    } else if (a == "--at") {
      const auto list = cli::parse_time_list(v);
      if (!list) return usage_error("--at needs comma-separated times in seconds, e.g. --at 1,11.5");
      at = *list;
      std::sort(at.begin(), at.end());
      has_at = true;
    } else {
      return usage_error("unknown option '" + std::string(a) + "'" +
                         did_you_mean(a, {"--cell", "--format", "--at", "--timeout", "--dds-config", "--help"}));
    }
  }

  Expected<dds::Participant> participant = dds::Participant::create(dds_config);
  if (!participant) {
    std::cerr << "sg echo: " << participant.error().message << '\n';
    return cli::kExitFailure;
  }
  auto graph_reader = participant->reader(dds::Topic::kSceneGraph);
  auto event_reader = participant->reader(dds::Topic::kEvents);
  if (!graph_reader || !event_reader) {
    std::cerr << "sg echo: " << (graph_reader ? event_reader.error() : graph_reader.error()).message << '\n';
    return cli::kExitFailure;
  }
  install_stop_handlers();

  const dds::Waiter waiter(*participant, {*graph_reader, *event_reader});
  std::optional<Snapshot> latest;   // newest snapshot received
  std::uint64_t printed_up_to = 0;  // the last event number the output reflects
  std::uint64_t following = 0;      // the run of sgd the output follows (SceneGraph_.run_id)
  bool started = false;
  std::map<std::uint64_t, Event> pending;
  auto last_activity = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> gap_since;

  LiveGraph graph;
  std::size_t next_at = 0;
  // With --at: the graph at every requested time the stream has now passed.
  // (nullopt: every time left)
  auto print_until = [&](std::optional<std::int64_t> stamp_ns) {
    for (; next_at < at.size() && (!stamp_ns || at[next_at] < *stamp_ns); ++next_at) {
      io::write_graph(std::cout, format, at[next_at], graph.sorted());
    }
    std::cout.flush();
  };

  auto print_snapshot = [&](const Snapshot& s) {
    if (has_at) {
      if (started) print_until(s.stamp_ns);
      graph.reset(s.triplets);
    } else {
      io::write_graph(std::cout, format, s.stamp_ns, s.triplets, s.cycle);
    }
    std::cout.flush();
    printed_up_to = s.event_number;
    following = s.run_id;
    started = true;
    pending.erase(pending.begin(), pending.upper_bound(printed_up_to));
    last_activity = std::chrono::steady_clock::now();
  };

  while (!stop_requested()) {
    waiter.wait(std::chrono::milliseconds(50));
    dds::take_each<sg_msgs_msg_dds__SceneGraph_>(*graph_reader, [&](const sg_msgs_msg_dds__SceneGraph_& m) {
      if (cell != m.cell) return;
      latest = Snapshot{m.run_id, m.cycle, m.event_number, dds::graph_stamp_ns(m.stamp), dds::to_triplets(m.triplets)};
      if (started && m.run_id != following) {
        // A restarted sgd (a new run) numbers its events from 1 again, and
        // its numbers may coincide with the old run's: start over from its
        // snapshot, keeping only the new run's events.
        printed_up_to = 0;
        for (auto it = pending.begin(); it != pending.end();) {
          it = it->second.run_id == m.run_id ? std::next(it) : pending.erase(it);
        }
        started = false;
      }
    });
    dds::take_each<sg_msgs_msg_dds__SceneGraphEvent_>(*event_reader, [&](const sg_msgs_msg_dds__SceneGraphEvent_& m) {
      if (cell != m.cell) return;
      if (started && m.run_id != following) {
        // Another run's event: the old run's late ones are dropped; the new
        // run's wait until its snapshot says a new run began.
        if (!latest || latest->run_id != m.run_id) return;
      }
      pending[m.event_number] =
          Event{m.run_id, m.cycle, dds::graph_stamp_ns(m.stamp), dds::to_triplets(m.added), dds::to_triplets(m.removed)};
    });

    if (!started) {
      if (latest) print_snapshot(*latest);
      continue;
    }
    while (!pending.empty() && pending.begin()->first <= printed_up_to) pending.erase(pending.begin());
    while (!pending.empty() && pending.begin()->first == printed_up_to + 1) {
      const Event& e = pending.begin()->second;
      if (has_at) {
        print_until(e.stamp_ns);
        graph.apply(e.added, e.removed);
      } else {
        io::write_changes(std::cout, format, e.stamp_ns, e.cycle, e.added, e.removed);
        std::cout.flush();
      }
      ++printed_up_to;
      pending.erase(pending.begin());
      last_activity = std::chrono::steady_clock::now();
      gap_since.reset();
    }
    // A gap (events lost, or a reset in sgd): heal from the snapshot once it
    // covers the missing events; if it never does, after a second anyway.
    const bool gap = (!pending.empty()) || (latest && latest->event_number > printed_up_to);
    if (gap) {
      if (!gap_since) gap_since = std::chrono::steady_clock::now();
      const bool covered = latest && latest->event_number > printed_up_to &&
                           (pending.empty() || latest->event_number + 1 >= pending.begin()->first);
      if ((covered && std::chrono::steady_clock::now() - *gap_since > std::chrono::milliseconds(200)) ||
          std::chrono::steady_clock::now() - *gap_since > std::chrono::seconds(1)) {
        if (latest) print_snapshot(*latest);
        gap_since.reset();
      }
    }
    if (has_at && started && next_at == at.size()) break;  // every requested time printed
    if (timeout &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_activity).count() > *timeout) {
      break;
    }
  }
  if (has_at) print_until(std::nullopt);
  return cli::kExitOk;
}

}  // namespace sg::tools
