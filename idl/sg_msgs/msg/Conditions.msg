# Topic /sg/<cell>/conditions (reliable, transient-local, depth 1): the truth
# of every watch of the cell, written when one flips or the list changes. A
# late joiner gets the newest at once: it holds every watch, not only the
# ones that flipped.

# stamp: the pose time of the event; frame_id: the cell's world frame.
std_msgs/Header header
uint64 run_id
# The graph event (rt/sg/<cell>/scene_graph_events) the truths stand at.
uint64 event_number
# Every watch, sorted by name.
WatchState[<=1024] watches
# Watches added or removed since the last message (by name).
string<=255[<=1024] added
string<=255[<=1024] removed
