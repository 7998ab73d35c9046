# sg::dds, the DDS edge: participants, topics, QoS, conversions and the pose
# publisher of the live sources (docs/DDS.md). Never on a cycle thread.
# Included as <sg/dds/...>.
add_library(sg_dds STATIC src/dds_edge.cpp src/graph_stream.cpp src/graph_subscriber.cpp src/options.cpp src/pose_publisher.cpp
            src/recording.cpp src/service.cpp)
add_library(sg::dds ALIAS sg_dds)
target_include_directories(sg_dds PUBLIC include)
target_link_libraries(sg_dds PUBLIC sg_io sg_msgs CycloneDDS::ddsc PRIVATE sg_warnings)
