// sg segment: a demonstration's pose log cut into actions
// (docs/DEMONSTRATION.md "Segmentation"): the log runs through the engine as
// sg eval runs it (log_run.hpp), and its graph events are cut by
// demo::segment() with the cell's [segment] settle and flicker times.

#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "demonstration_log.hpp"
#include "log_run.hpp"
#include "sg/cell_model.hpp"
#include "sg/demonstration/segment.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/time_text.hpp"
#include "sg/scene_state.hpp"

namespace sg::tools {

std::optional<SegmentedLog> segment_log(const std::string& tool, const std::filesystem::path& poses,
                                        const CellModel& model, std::int64_t period_ns) {
  std::optional<LogRun> log = LogRun::load(tool, poses, model, period_ns);
  if (!log) return std::nullopt;
  SegmentedLog out;
  std::vector<demo::GraphEvent> events;
  if (!log->empty()) {
    SceneState state(model);
    state.set_period_ns(period_ns);
    log->run(
        state, [](std::int64_t) {},
        [&](std::int64_t t, std::uint64_t, const StepResult& r) {
          if (!r.changed) return;
          events.push_back({t, io::named(model, state, r.added), io::named(model, state, r.removed)});
          for (const Triplet& x : r.added) {
            for (const ObjectIndex i : {x.subject, x.object}) {
              out.types[std::string(state.object_id(i))] = model.types()[state.object(i).type.value()].name;
            }
          }
        });
  }
  demo::SegmentOptions options;
  options.settle_ns = io::round_to_ns(model.config().segment.settle_s);
  options.flicker_ns = io::round_to_ns(model.config().segment.flicker_s);
  out.segmentation = demo::segment(events, options);
  return out;
}

namespace {

constexpr const char* kDescription = R"(Cuts a demonstration into actions. The pose log runs through the engine as
'sg eval' runs it; its graph's changes are then cut: with a gripper in the
cell (an object that holds something in the log), an action begins when the
gripper starts holding an object and ends when the holding has ended and
the graph has settled (no change for the cell's [segment] settle_ms,
default 500); without one, each burst of changes between settled graphs is
an action. A change undone within [segment] flicker_ms (default 100) is
flicker and dropped. The graph's first burst, coming up from nothing, is the
initial state. For each action: its start and end (its first and last
change), the gripper and what it held, the objects it touched, and its
effects (the triplets of those objects added and deleted between the graph
before and after it); with --format json also those two graphs.
Output: text (default), or one JSON object. Exit 0 on success (also when
there is no action), 2 on bad arguments, a bad config or an unreadable
log.)";

struct Options {
  LogOptions log;
  io::Format format = io::Format::kText;
};

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg segment", kDescription);
  CLI::App& app = line.app();
  add_log_options(app, o.log, "the demonstration's pose log");
  cli::add_format_option(app, o.format);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

nlohmann::json triplets_json(const auto& list) {
  nlohmann::json out = nlohmann::json::array();
  for (const io::NamedTriplet& t : list) out.push_back({t.subject, t.relation, t.object});
  return out;
}

void print_text(const demo::Segmentation& s) {
  std::cout << s.actions.size() << (s.actions.size() == 1 ? " action" : " actions");
  if (s.flicker_dropped > 0) std::cout << " (" << s.flicker_dropped << " changes dropped as flicker)";
  std::cout << '\n';
  for (std::size_t i = 0; i < s.actions.size(); ++i) {
    const demo::Action& a = s.actions[i];
    std::cout << "action " << i + 1 << ": t=" << io::format_time_text(a.start_ns) << " .. "
              << io::format_time_text(a.end_ns);
    if (!a.gripper.empty()) std::cout << ", " << a.gripper << " holding " << a.held;
    std::cout << "; objects:";
    for (const std::string& o : a.objects) std::cout << ' ' << o;
    std::cout << '\n';
    for (const io::NamedTriplet& t : a.added) std::cout << "  + " << demo::atom_text(t) << '\n';
    for (const io::NamedTriplet& t : a.deleted) std::cout << "  - " << demo::atom_text(t) << '\n';
  }
}

void print_json(const demo::Segmentation& s) {
  nlohmann::json out;
  out["initial"] = triplets_json(s.initial);
  out["flicker_dropped"] = s.flicker_dropped;
  out["actions"] = nlohmann::json::array();
  for (const demo::Action& a : s.actions) {
    nlohmann::json j;
    j["start"] = nlohmann::json::parse(io::format_time_json(a.start_ns));
    j["end"] = nlohmann::json::parse(io::format_time_json(a.end_ns));
    j["gripper"] = a.gripper.empty() ? nlohmann::json() : nlohmann::json(a.gripper);
    j["held"] = a.held.empty() ? nlohmann::json() : nlohmann::json(a.held);
    j["objects"] = a.objects;
    j["added"] = triplets_json(a.added);
    j["deleted"] = triplets_json(a.deleted);
    j["before"] = triplets_json(a.before);
    j["after"] = triplets_json(a.after);
    out["actions"].push_back(std::move(j));
  }
  std::cout << out.dump() << '\n';
}

int run(const Options& o) {
  std::optional<CellModel> model = o.log.load_cell("sg segment");
  if (!model) return cli::kExitBadInput;
  const std::optional<SegmentedLog> s = segment_log("sg segment", o.log.poses, *model, o.log.period_for(*model));
  if (!s) return cli::kExitBadInput;
  o.format == io::Format::kJson ? print_json(s->segmentation) : print_text(s->segmentation);
  return cli::kExitOk;
}

}  // namespace

int segment_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
