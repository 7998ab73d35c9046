# One pose source of the cell, as sgd saw it (Status.sources).
string<=63 name
# Frames taken from it, and frames missing between them (gaps in its sequence numbers).
uint64 frames
uint64 frames_lost
# Its frames refused whole (a stamp going back) and its objects refused.
uint64 frames_refused
uint64 objects_refused
uint64 last_sequence_number
builtin_interfaces/Time last_stamp
# Seconds since its last frame (sgd's clock).
float64 age_s
