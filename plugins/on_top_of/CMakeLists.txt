sg_add_plugin(on_top_of SOURCES on_top_of.cpp)
