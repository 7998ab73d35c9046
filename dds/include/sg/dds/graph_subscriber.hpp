// A follower of a cell's graph stream on DDS: the scene_graph and
// scene_graph_events readers, and the protocol (graph_stream.hpp) over them.
// sg echo and sg dot follow the graph with it.
#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include "sg/dds/dds_edge.hpp"
#include "sg/dds/graph_stream.hpp"

namespace sg::dds {

class GraphSubscriber {
 public:
  // The readers, or Cyclone's reason.
  static Expected<GraphSubscriber> create(const Participant& participant);
  GraphSubscriber(GraphSubscriber&&) noexcept = default;

  // Waits up to `timeout` for a sample, then says what follows from all
  // that came (GraphFollower::poll).
  std::vector<GraphFollower::Record> poll(std::chrono::milliseconds timeout);
  [[nodiscard]] const GraphFollower& follower() const noexcept { return follower_; }

 private:
  GraphSubscriber(const Participant& p, dds_entity_t graph, dds_entity_t events);
  // Whether the writer of that publication handle is still matched.
  bool alive(GraphFollower::WriterId writer) const;
  dds_entity_t graph_, events_;
  std::unique_ptr<Waiter> waiter_;
  GraphFollower follower_;
};

}  // namespace sg::dds
