sg_add_plugin(orientation SOURCES orientation.cpp)
