# Pose sources: what feeds a cell's poses topic besides a robot's own driver.
if(SG_WITH_MUJOCO AND SG_WITH_DDS)   # --publish is a DDS source
  add_subdirectory(sim)          # sg-sim, the scenario player (kinematic and MuJoCo)
endif()
if(SG_WITH_DDS)
  add_subdirectory(tcp_bridge)   # sg-bridge-tcp, a TCP pose server (PyRep, a robot) as a DDS source
endif()
