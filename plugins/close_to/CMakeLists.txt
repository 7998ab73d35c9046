sg_add_plugin(close_to SOURCES close_to.cpp)
