# One object's pose in a PoseArray.
int8 CLOSED_UNKNOWN = -1
int8 OPEN = 0
int8 CLOSED = 1

# The object's name in the cell, "cube_1": 1 to 63 bytes of printable UTF-8
# (unbounded here so that sgd refuses a longer one alone, not the whole frame).
string id
# A type of the cell's config, "cube"; an object keeps its type while it is in the cell.
string type
# Bounding-box centre (grippers: the tool point) in the world frame, metres;
# a unit quaternion (x, y, z, w).
geometry_msgs/Pose pose
# Grippers: CLOSED or OPEN. CLOSED_UNKNOWN for other objects, or to keep the last.
int8 closed
