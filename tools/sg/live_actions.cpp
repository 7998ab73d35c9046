#include "live_actions.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <iostream>
#include <optional>
#include <set>

#include "sg/dds/dds_edge.hpp"
#include "sg/dds/graph_subscriber.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/time_text.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {

CLI::Option* add_live_cell_options(CLI::App& app, LiveCellOptions& o) {
  CLI::Option* cell = app.add_option("--cell", o.cell, "follow this live cell (sgd's --cell) instead of a log")
                          ->option_text("NAME")
                          ->check([](const std::string& c) { return check_cell_name(c); });
  app.add_option("--timeout", o.timeout,
                 "with --cell: stop once nothing arrived for S seconds\n"
                 "(default: run until SIGINT or SIGTERM)")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  return cell;
}

demo::SegmentOptions segment_options(const CellModel& model) {
  demo::SegmentOptions options;
  options.settle_ns = io::round_to_ns(model.config().segment.settle_s);
  options.flicker_ns = io::round_to_ns(model.config().segment.flicker_s);
  return options;
}

int follow_live_cut(const std::string& tool, const LiveCellOptions& o, const CellModel& model, const LiveCut& live) {
  bool bad_config = false;
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config, o.cell, &bad_config);
  if (!participant) {
    std::cerr << tool << ": " << participant.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  Expected<dds::GraphSubscriber> subscriber = dds::GraphSubscriber::create(*participant);
  // The poses, for the objects' types: a gripper is known by its type, and
  // a task's objects are mapped by theirs.
  Expected<dds_entity_t> poses = participant->reader(dds::Topic::kPoses);
  if (!subscriber || !poses) {
    std::cerr << tool << ": " << (subscriber ? poses.error().message : subscriber.error().message) << '\n';
    return cli::kExitFailure;
  }
  install_stop_handlers();
  std::map<std::string, std::string> own_types;
  std::map<std::string, std::string>& types = live.types != nullptr ? *live.types : own_types;
  demo::Segmenter cut(segment_options(model));
  bool started = false;
  std::int64_t stamp_ns = INT64_MIN;  // the newest stamp of the stream
  auto stamp_at = std::chrono::steady_clock::now();
  auto last_record = stamp_at;
  std::optional<std::size_t> told;  // events_taken() when on_quiet_graph was last called
  while (!stop_requested()) {
    const std::vector<dds::GraphFollower::Record> records = subscriber->poll(std::chrono::milliseconds(50));
    std::optional<std::int64_t> pose_stamp;
    dds::take_each<sg_msgs_msg_dds__PoseArray_>(*poses, [&](const sg_msgs_msg_dds__PoseArray_& msg) {
      pose_stamp = std::max(pose_stamp.value_or(INT64_MIN), dds::from_stamp(msg.header_.stamp_));
      for (std::uint32_t i = 0; i < msg.objects_._length; ++i) {
        const sg_msgs_msg_dds__ObjectPose_& p = msg.objects_._buffer[i];
        const std::string id(dds::text_of(p.id_));
        if (types.count(id) != 0) continue;
        const std::optional<TypeId> type = model.find_type(dds::text_of(p.type_));
        if (!type) continue;  // sgd refuses it too
        types[id] = model.types()[type->value()].name;
        if (model.types()[type->value()].is_gripper) cut.add_gripper(id);
      }
    });
    const auto now = std::chrono::steady_clock::now();
    // The stream's clock: the newest pose time seen (poses come at the
    // source's pace, whatever it is), and between poses the wall clock's.
    if (pose_stamp && *pose_stamp > stamp_ns) {
      stamp_ns = *pose_stamp;
      stamp_at = now;
    }
    for (const dds::GraphFollower::Record& r : records) {
      last_record = now;
      if (r.stamp_ns > stamp_ns) {
        stamp_ns = r.stamp_ns;
        stamp_at = now;
      }
      if (r.kind == dds::GraphFollower::Record::Kind::kChanges) {
        cut.add({r.stamp_ns, r.added, r.removed});
        continue;
      }
      if (!started) {
        started = true;
        std::cerr << tool << ": following cell " << o.cell << " from event " << r.event_number << " ("
                  << r.triplets.size() << " triplets)\n";
        // A graph with events behind it is the state the cell is in; sgd's
        // first (event 0) is the empty graph, which the first burst fills.
        if (r.event_number > 0) cut.start_from({r.triplets.begin(), r.triplets.end()});
        continue;
      }
      // After a gap, or a new run of sgd: the snapshot's difference from
      // the graph followed is one change.
      std::cerr << tool << ": the graph was healed from its snapshot at event " << r.event_number << " ("
                << (r.why == dds::GraphFollower::Record::Why::kNewRun ? "a new run of sgd" : "events were lost")
                << "): its difference counts as one change\n";
      if (!r.added.empty() || !r.removed.empty()) cut.add({r.stamp_ns, r.added, r.removed});
    }
    if (started) {
      const std::int64_t stream_now =
          stamp_ns + std::chrono::duration_cast<std::chrono::nanoseconds>(now - stamp_at).count();
      for (const demo::Action& a : cut.advance(stream_now)) {
        if (!live.on_action(a)) return cli::kExitOk;
      }
      if (live.on_quiet_graph && !cut.in_action() && told != cut.events_taken()) {
        told = cut.events_taken();
        live.on_quiet_graph(cut.graph());
      }
    }
    if (o.timeout && std::chrono::duration<double>(now - last_record).count() > *o.timeout) break;
  }
  if (!started && !stop_requested()) {
    std::cerr << tool << ": no scene graph of cell " << o.cell << " came within " << number_text(*o.timeout)
              << " s; is sgd running for this cell, with the same --dds-config?\n";
    return cli::kExitFailure;
  }
  if (cut.in_action()) std::cerr << tool << ": stopped while an action was under way; it is not counted\n";
  return cli::kExitOk;
}

}  // namespace sg::tools
