# Pose sources: what feeds a cell's poses topic besides a robot's own driver.
add_subdirectory(sim)          # sg-sim, the scenario player (kinematic and MuJoCo)
add_subdirectory(tcp_bridge)   # sg-bridge-tcp, a TCP pose server (PyRep, a robot) as a DDS source
