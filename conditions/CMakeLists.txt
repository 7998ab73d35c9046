# The condition language (docs/CONDITIONS.md): parsing and checking what a
# cobot program asks of the graph. Engine-side, like step(): no DDS, no
# threads; sg check, sgd and the client library share it.
add_library(sg_conditions STATIC src/action.cpp src/condition.cpp src/evaluate.cpp src/watch.cpp)
add_library(sg::conditions ALIAS sg_conditions)
target_include_directories(sg_conditions PUBLIC include)
target_link_libraries(sg_conditions PUBLIC sg::core PRIVATE sg::toml_reader sg_warnings)
