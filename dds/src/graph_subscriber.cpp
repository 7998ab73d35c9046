#include "sg/dds/graph_subscriber.hpp"

#include <array>

namespace sg::dds {

Expected<GraphSubscriber> GraphSubscriber::create(const Participant& participant) {
  auto graph = participant.reader(Topic::kSceneGraph);
  if (!graph) return graph.error();
  auto events = participant.reader(Topic::kEvents);
  if (!events) return events.error();
  return GraphSubscriber(participant, *graph, *events);
}

GraphSubscriber::GraphSubscriber(const Participant& p, dds_entity_t graph, dds_entity_t events)
    : graph_(graph), events_(events), waiter_(std::make_unique<Waiter>(p, std::initializer_list<dds_entity_t>{graph, events})) {}

bool GraphSubscriber::alive(GraphFollower::WriterId writer) const { return publication_matched(graph_, writer); }

std::vector<GraphFollower::Record> GraphSubscriber::poll(std::chrono::milliseconds timeout) {
  waiter_->wait(timeout);
  const auto now = GraphFollower::Clock::now();
  take_each<sg_msgs_msg_dds__SceneGraph_>(
      graph_, [&](const sg_msgs_msg_dds__SceneGraph_& m, const dds_sample_info_t& info) {
        follower_.take(to_snapshot(m), info.publication_handle, now);
      });
  take_each<sg_msgs_msg_dds__SceneGraphEvent_>(
      events_, [&](const sg_msgs_msg_dds__SceneGraphEvent_& m, const dds_sample_info_t& info) {
        follower_.take(to_event(m), info.publication_handle, now);
      });
  return follower_.poll(now, [this](GraphFollower::WriterId w) { return alive(w); });
}

}  // namespace sg::dds
