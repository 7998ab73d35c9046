# Topic /sg/poses (DDS rt/sg/poses): one frame of a pose source.
string<=63 cell
uint64 sequence_number
float64 stamp
ObjectPose[<=10000] objects
