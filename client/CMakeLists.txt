# sg::client, <sg/client.hpp>: the client library of cobot programs
# (docs/CLIENT.md). Its header names no DDS type; sg::dds stays private.
# One compilation, two libraries: sg_client (shared, installed, exported as
# sg::client) and sg_client_static (for the sg tool and the Python module, so
# that neither needs a run path to the shared library).
add_library(sg_client_objects OBJECT src/client.cpp)
target_include_directories(sg_client_objects PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(sg_client_objects PRIVATE sg_dds sg_warnings)

add_library(sg_client_static STATIC $<TARGET_OBJECTS:sg_client_objects>)
target_include_directories(sg_client_static PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sg_client_static PUBLIC sg_dds)

add_library(sg_client SHARED $<TARGET_OBJECTS:sg_client_objects>)
add_library(sg::client ALIAS sg_client)
target_include_directories(sg_client PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(sg_client PUBLIC cxx_std_17)
target_link_libraries(sg_client PRIVATE sg_dds)
set_target_properties(sg_client PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      EXPORT_NAME client)

# import sg: the Python module, built into <build>/python (PYTHONPATH).
# Not under a sanitizer: a sanitized extension does not load into the
# interpreter, which is not (its runtime's symbols are missing there).
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(SG_SANITIZE)
  message(STATUS "SG_SANITIZE is set: no Python module (the interpreter is not sanitized)")
elseif(pybind11_FOUND)
  pybind11_add_module(sg_python MODULE python/sg_module.cpp)
  set_target_properties(sg_python PROPERTIES OUTPUT_NAME sg LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(sg_python PRIVATE sg_client_static)
  set(SG_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the Python the module is built for")
else()
  message(STATUS "pybind11 not found (Debian: pybind11-dev): no Python module")
endif()

# examples/client/stack.cpp, built against sg::client as a program out of
# the tree would be (the tests run it; not installed).
add_executable(sg_example_stack ${PROJECT_SOURCE_DIR}/examples/client/stack.cpp)
target_link_libraries(sg_example_stack PRIVATE sg::client sg_warnings)
set_target_properties(sg_example_stack PROPERTIES OUTPUT_NAME stack
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples/client)
