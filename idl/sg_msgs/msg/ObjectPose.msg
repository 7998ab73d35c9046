# One object's pose in a PoseArray (see idl/sg_msgs.idl).
string<=63 id
string<=63 type
float64[3] position      # bounding-box centre (grippers: tool point), world, metres
float64[4] orientation   # unit quaternion [x, y, z, w]
int16 closed             # grippers: 1 closed, 0 open; -1 not given
