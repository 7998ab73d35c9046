sg_add_plugin(derived SOURCES derived.cpp LIBRARIES sg_plugin_support)
