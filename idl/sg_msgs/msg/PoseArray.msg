# Topic /sg/poses (DDS rt/sg/poses): one frame of a pose source.
string<=63 cell
uint64 sequence_number
builtin_interfaces/Time stamp   # the frame's time, the source's clock
ObjectPose[<=10000] objects
