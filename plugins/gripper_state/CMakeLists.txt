sg_add_plugin(gripper_state SOURCES gripper_state.cpp)
