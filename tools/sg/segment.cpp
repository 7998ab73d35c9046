// sg segment: a demonstration's pose log cut into actions
// (docs/DEMONSTRATION.md "Segmentation"): the log runs through the engine as
// sg eval runs it (log_run.hpp), and its graph events are cut by
// demo::segment() with the cell's [segment] settle and flicker times. With
// --cell, a live cell's graph is cut as it comes (live_actions.hpp) and each
// action is published on rt/sg/<cell>/actions as it ends.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "demonstration_log.hpp"
#include "live_actions.hpp"
#include "log_run.hpp"
#include "sg/cell_model.hpp"
#include "sg/dds/dds_edge.hpp"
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
  demo::SegmentOptions options = segment_options(model);
  for (const auto& [id, type] : out.types) {
    if (model.types()[model.find_type(type)->value()].is_gripper) options.grippers.insert(id);
  }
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
before and after it); with --format json also those two graphs. A gripper
is an object of a gripper type, or one that holds something.
Output: text (default), or one JSON object.
With --cell NAME instead of --poses: follows the live cell's graph (as sgd
publishes it) and cuts it as it comes, with the same times; each action is
printed (json: one object per line) and published on rt/sg/<cell>/actions
(sg_msgs/msg/Action, reliable, transient-local, keep-last 16) once it is
over: the graph settled after the release, past the flicker time.
Exit 0 on success (also when there is no action, or when stopped), 1 when
live and no graph came within --timeout or DDS failed, 2 on bad arguments,
a bad config or an unreadable log.)";

struct Options {
  LogOptions log;
  LiveCellOptions live;
  io::Format format = io::Format::kText;
};

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg segment", kDescription);
  CLI::App& app = line.app();
  CLI::Option* poses = add_log_options(app, o.log, "the demonstration's pose log (or --cell)", false);
  CLI::Option* cell = add_live_cell_options(app, o.live);
  cell->excludes(poses);
  cli::add_format_option(app, o.format);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (poses->count() == 0 && cell->count() == 0) {
    std::cerr << "sg segment: --poses LOG.jsonl or --cell NAME is required (see 'sg segment --help')\n";
    return cli::kExitBadInput;
  }
  return o;
}

nlohmann::json triplets_json(const auto& list) {
  nlohmann::json out = nlohmann::json::array();
  for (const io::NamedTriplet& t : list) out.push_back({t.subject, t.relation, t.object});
  return out;
}

void print_action(std::size_t number, const demo::Action& a) {
  std::cout << "action " << number << ": t=" << io::format_time_text(a.start_ns) << " .. "
            << io::format_time_text(a.end_ns);
  if (!a.gripper.empty()) std::cout << ", " << a.gripper << " holding " << a.held;
  std::cout << "; objects:";
  for (const std::string& o : a.objects) std::cout << ' ' << o;
  std::cout << '\n';
  for (const io::NamedTriplet& t : a.added) std::cout << "  + " << demo::atom_text(t) << '\n';
  for (const io::NamedTriplet& t : a.deleted) std::cout << "  - " << demo::atom_text(t) << '\n';
}

void print_text(const demo::Segmentation& s) {
  std::cout << s.actions.size() << (s.actions.size() == 1 ? " action" : " actions");
  if (s.flicker_dropped > 0) std::cout << " (" << s.flicker_dropped << " changes dropped as flicker)";
  std::cout << '\n';
  for (std::size_t i = 0; i < s.actions.size(); ++i) print_action(i + 1, s.actions[i]);
}

nlohmann::json action_json(const demo::Action& a) {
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
  return j;
}

void print_json(const demo::Segmentation& s) {
  nlohmann::json out;
  out["initial"] = triplets_json(s.initial);
  out["flicker_dropped"] = s.flicker_dropped;
  out["actions"] = nlohmann::json::array();
  for (const demo::Action& a : s.actions) out["actions"].push_back(action_json(a));
  std::cout << out.dump() << '\n';
}

// An Action_ sample whose storage this object owns.
class ActionMessage {
 public:
  const sg_msgs_msg_dds__Action_& fill(std::uint64_t run_id, std::uint64_t number, const demo::Action& a) {
    sample_.header_ = dds::header(a.end_ns);
    sample_.run_id_ = run_id;
    sample_.number_ = number;
    sample_.start_ = dds::clamped_stamp(a.start_ns);
    sample_.end_ = dds::clamped_stamp(a.end_ns);
    dds::copy_string(sample_.gripper_, a.gripper);
    dds::copy_string(sample_.held_, a.held);
    objects_.assign(a.objects.size(), {});
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
      std::memcpy(objects_[i].data(), a.objects[i].data(), std::min<std::size_t>(a.objects[i].size(), 63));
    }
    sample_.objects_ = {static_cast<std::uint32_t>(objects_.size()), static_cast<std::uint32_t>(objects_.size()),
                        reinterpret_cast<char(*)[64]>(objects_.data()), false};
    dds::fill_triplets(a.added, added_, sample_.added_);
    dds::fill_triplets(a.deleted, deleted_, sample_.deleted_);
    const std::vector<io::NamedTriplet> before(a.before.begin(), a.before.end()), after(a.after.begin(), a.after.end());
    dds::fill_triplets(before, before_, sample_.before_);
    dds::fill_triplets(after, after_, sample_.after_);
    return sample_;
  }

 private:
  std::vector<std::array<char, 64>> objects_;
  std::vector<sg_msgs_msg_dds__Triplet_> added_, deleted_, before_, after_;
  sg_msgs_msg_dds__Action_ sample_{};
};

int run_live(const Options& o, const CellModel& model) {
  bool bad_config = false;
  Expected<dds::Participant> participant = dds::Participant::create(o.live.dds_config, o.live.cell, &bad_config);
  if (!participant) {
    std::cerr << "sg segment: " << participant.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  const Expected<dds_entity_t> writer = participant->writer(dds::Topic::kActions);
  if (!writer) {
    std::cerr << "sg segment: " << writer.error().message << '\n';
    return cli::kExitFailure;
  }
  const std::uint64_t run_id = dds::new_run_id();
  std::uint64_t number = 0;
  ActionMessage message;
  LiveCut live;
  live.on_action = [&](const demo::Action& a) {
    ++number;
    if (o.format == io::Format::kJson) {
      nlohmann::json j = action_json(a);
      j["number"] = number;
      std::cout << j.dump() << '\n';
    } else {
      print_action(number, a);
    }
    std::cout.flush();
    const dds_return_t rc = dds_write(*writer, &message.fill(run_id, number, a));
    if (rc < 0) std::cerr << "sg segment: cannot publish action " << number << ": " << dds_strretcode(rc) << '\n';
    return true;
  };
  const int exit = follow_live_cut("sg segment", o.live, model, live);
  if (exit == cli::kExitOk) {
    std::cerr << "sg segment: " << number << (number == 1 ? " action" : " actions") << " published on "
              << dds::topic_name(dds::Topic::kActions, o.live.cell) << '\n';
  }
  return exit;
}

int run(const Options& o) {
  std::optional<CellModel> model = o.log.load_cell("sg segment");
  if (!model) return cli::kExitBadInput;
  if (!o.live.cell.empty()) return run_live(o, *model);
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
