# Topic /sg/<cell>/actions (reliable, transient-local, depth 16): one action
# of what is done in the cell, as `sg segment --cell` cuts the live graph
# (docs/DEMONSTRATION.md "Segmentation"), written once it is over: the graph
# settled after the release, past the flicker time. A late joiner gets the
# last 16.

# stamp: the action's last change (the sources' clock); frame_id: the cell's
# world frame.
std_msgs/Header header
# Actions of one run of the segmenter are numbered 1, 2, 3, ...; run_id is
# new at its every start, never 0.
uint64 run_id
uint64 number
# Its first change and its last (the last is the header's stamp).
builtin_interfaces/Time start
builtin_interfaces/Time end
# The gripper that held, and what it held; both empty for a burst of changes
# without a gripper.
string<=63 gripper
string<=63 held
# The objects it touched: the held one and those whose relations changed
# (not the gripper), sorted.
string<=63[<=65535] objects
# Its effects: the triplets among its objects that hold after it and not
# before, and the other way round.
Triplet[<=65535] added
Triplet[<=65535] deleted
# The whole graph just before its first change and just after its last.
Triplet[<=65535] before
Triplet[<=65535] after
