# Topic /sg/<cell>/scene_graph_events (reliable, depth 256): what one cycle
# changed. Events of a run are numbered 1, 2, 3, ... without gaps: a subscriber
# that sees a gap heals it from the scene_graph snapshot.

# stamp: the pose time of that cycle; frame_id: the cell's world frame.
std_msgs/Header header
uint64 run_id
uint64 event_number
uint64 cycle
Triplet[<=65535] added
Triplet[<=65535] removed
