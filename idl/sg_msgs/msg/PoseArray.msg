# Topic /sg/<cell>/poses: one frame of one pose source of the cell.
# Several sources may publish in one cell; every frame of every source is read.

# stamp: the frame's time on the source's clock (must not go back within a
# source); frame_id: the cell's world frame.
std_msgs/Header header
# Who sends it ("camera_1", "robot"): a source's frames are counted, and their
# sequence numbers and stamps checked, apart from the others'. May be empty.
# At most 63 bytes; ids and types too (sgd refuses longer ones, counted).
string source
# Per source: 1, 2, 3, ...; a gap counts as lost frames.
uint64 sequence_number
ObjectPose[] objects
# Ids that leave the cell with this frame, with their triplets (taken before objects).
string[] removed
