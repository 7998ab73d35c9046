sg_add_plugin(holding SOURCES holding.cpp LIBRARIES sg_plugin_support)
