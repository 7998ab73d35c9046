sg_add_plugin(derived SOURCES derived.cpp)
