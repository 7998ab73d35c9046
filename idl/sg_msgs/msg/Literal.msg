# One literal of a condition ("on_top_of(cube_1, cube_2)", "not
# holding(gripper_1, cube_1)"), under the nearest binding, and its truth.
string text
bool holds
