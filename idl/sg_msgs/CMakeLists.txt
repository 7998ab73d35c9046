# sg_msgs as a ROS 2 interface package: copy this folder into a colcon
# workspace's src/ and `colcon build --packages-select sg_msgs`. sg itself does
# not build this file; it writes the DDS IDL of the same .msg files with
# idl/msg_to_dds_idl.py (docs/DDS.md, "From ROS 2").
cmake_minimum_required(VERSION 3.8)
project(sg_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Action.msg"
  "msg/Binding.msg"
  "msg/Conditions.msg"
  "msg/InputErrorCount.msg"
  "msg/Literal.msg"
  "msg/ObjectPose.msg"
  "msg/PoseArray.msg"
  "msg/Reason.msg"
  "msg/SceneGraph.msg"
  "msg/SceneGraphEvent.msg"
  "msg/SourceStatus.msg"
  "msg/Status.msg"
  "msg/Triplet.msg"
  "msg/WatchState.msg"
  "srv/Check.srv"
  "srv/Watch.srv"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
