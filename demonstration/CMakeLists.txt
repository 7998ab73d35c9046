# Programming by demonstration (docs/DEMONSTRATION.md): a demonstration's
# graph events cut into actions. Works on named triplets, so that a pose log
# run offline and sgd's live event stream are cut the same way.
add_library(sg_demonstration STATIC src/learn.cpp src/segment.cpp src/task.cpp)
add_library(sg::demonstration ALIAS sg_demonstration)
target_include_directories(sg_demonstration PUBLIC include)
target_link_libraries(sg_demonstration PUBLIC sg::io PRIVATE sg_warnings)
