# Topic /sg/<cell>/scene_graph (reliable, transient-local, depth 1): the whole
# graph, after every change. A late subscriber gets the current one at once.

# stamp: the pose time of the cycle the graph stands after (the sources' clock);
# frame_id: the cell's world frame.
std_msgs/Header header
# This run of sgd: new at every start, never 0.
uint64 run_id
# The cycle the graph stands after.
uint64 cycle
# The last event folded into it.
uint64 event_number
Triplet[<=65535] triplets
