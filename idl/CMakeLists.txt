# The DDS types of sg's topics. The .msg files of the ROS 2 interface package
# sg_msgs/ (and of the ROS 2 messages it uses, ros/) are the source; the IDL is
# written from them at build time as ROS 2's rosidl_generator_dds_idl writes it
# (msg_to_dds_idl.py), then compiled by Cyclone DDS's idlc (C) into one static
# library.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(sg_msg_packages
    ${CMAKE_CURRENT_SOURCE_DIR}/ros/builtin_interfaces ${CMAKE_CURRENT_SOURCE_DIR}/ros/std_msgs
    ${CMAKE_CURRENT_SOURCE_DIR}/ros/geometry_msgs ${CMAKE_CURRENT_SOURCE_DIR}/ros/diagnostic_msgs
    ${CMAKE_CURRENT_SOURCE_DIR}/sg_msgs)
file(GLOB sg_msg_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros/*/msg/*.msg
     ${CMAKE_CURRENT_SOURCE_DIR}/sg_msgs/msg/*.msg ${CMAKE_CURRENT_SOURCE_DIR}/sg_msgs/srv/*.srv)
set(sg_msgs_idl ${CMAKE_CURRENT_BINARY_DIR}/sg_msgs.idl)
add_custom_command(
  OUTPUT ${sg_msgs_idl}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_dds_idl.py --out ${sg_msgs_idl} ${sg_msg_packages}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_dds_idl.py ${sg_msg_files}
  COMMENT "Writing the DDS IDL of sg_msgs from its .msg files"
  VERBATIM)
add_custom_target(sg_msgs_idl DEPENDS ${sg_msgs_idl})
idlc_generate(TARGET sg_msgs_generated FILES ${sg_msgs_idl} DEFAULT_EXTENSIBILITY final)
add_dependencies(sg_msgs_generated sg_msgs_idl)
add_library(sg_msgs STATIC)
target_link_libraries(sg_msgs PRIVATE sg_msgs_generated PUBLIC CycloneDDS::ddsc)
target_include_directories(sg_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

# The full ROS 2 message definitions of sg_msgs's messages (ros2msg, as
# rosbag2 stores them), for the schemas of MCAP recordings: a header of
# constants, <sg_msgs_definitions.hpp>.
set(sg_msgs_definitions ${CMAKE_CURRENT_BINARY_DIR}/sg_msgs_definitions.hpp)
add_custom_command(
  OUTPUT ${sg_msgs_definitions}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/msg_definitions.py --out ${sg_msgs_definitions}
          ${sg_msg_packages}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/msg_definitions.py ${sg_msg_files}
  COMMENT "Writing the ROS 2 message definitions of sg_msgs from its .msg files"
  VERBATIM)
add_custom_target(sg_msgs_definitions DEPENDS ${sg_msgs_definitions})
add_dependencies(sg_msgs sg_msgs_definitions)
