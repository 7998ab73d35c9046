# cmake -DSG=<sg executable> -DCELL_DIR=<dir with cell.toml, tray_poses.jsonl, plugins/>
#       -P check_eval.cmake
# Runs `sg eval` on the example cell and checks, exactly, when
# (cube_1, inside, tray_1) appears and disappears.
execute_process(
  COMMAND ${SG} eval --config ${CELL_DIR}/cell.toml --poses ${CELL_DIR}/tray_poses.jsonl
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "sg eval exited ${status}:\n${err}")
endif()
string(REGEX MATCHALL "t=[0-9.]+ [+-] \\(cube_1, inside, tray_1\\)" inside_changes "${out}")
# The cube is in from t = 2 to t = 4. The log sends a pose only when it
# changes, and the cube jumps 30 cm at once: the pose filter's gate takes
# such a jump after 50 ms without a sample that contradicts it, and the
# 50 ms dwell shows the change 50 ms after that.
set(expected "t=2.100 + (cube_1, inside, tray_1);t=4.100 - (cube_1, inside, tray_1)")
if(NOT inside_changes STREQUAL expected)
  message(FATAL_ERROR "inside changes:\n  ${inside_changes}\nexpected:\n  ${expected}\nsg eval said:\n${out}${err}")
endif()
message(STATUS "inside: ${inside_changes}")
