# Topic /sg/<cell>/status (reliable, transient-local, depth 1): once a second.
# Also on /diagnostics as a diagnostic_msgs/DiagnosticArray.

# stamp: the wall-clock time of this status; frame_id: empty.
std_msgs/Header header
# Which sgd: its run (as on the graph topics), host and process.
uint64 run_id
string<=255 host
int32 pid
float64 uptime_s
uint64 cycles
# Cycles whose deadline passed.
uint64 overruns
float64 period_us
# step() time over the last status interval.
float64 compute_p50_us
float64 compute_p99_us
float64 compute_max_us
uint64 frames_received
# Frames missing in the sources' sequence numbers, plus those Cyclone reported lost.
uint64 frames_lost
# Samples Cyclone rejected (reader resource limits).
uint64 frames_rejected
# Refused frames and objects, all reasons; by reason below.
uint64 input_errors
InputErrorCount[<=32] input_errors_by_reason
# Cycles whose changes did not fit the change queue.
uint64 changes_dropped
uint32 objects
# Objects that left: removed by a source, or retired after retire_after_ms unseen.
uint64 objects_removed
uint64 objects_retired
uint32 pool_used
uint32 pool_capacity
# Triplets that did not fit the pool.
uint64 pool_full
# Plugin evaluate calls that returned an error, and the first of the run in
# words ("plugin 'inside' (relation 'inside') on (part_3, tray_1): evaluate
# returned -3 (SG_ERR_STATE)"); empty when none.
uint64 plugin_errors
string<=255 first_plugin_error
# Endpoints of the cell's topics that asked for QoS sgd does not offer, or offered what it does not ask.
uint64 incompatible_qos
SourceStatus[<=256] sources
# No pose for longer than the cell's stale_after_ms.
string<=63[<=1024] stale_objects
# What the real-time set-up obtained.
string<=255 realtime
# Condition checks and watches (docs/DDS.md "Conditions and watches").
# Requests answered (check and watch services), and those refused because the request queue was full.
uint64 requests_answered
uint64 requests_refused
uint32 request_queue_capacity
uint32 watches
uint32 watch_capacity
# Watches refused because the watch list was full.
uint64 watches_refused
