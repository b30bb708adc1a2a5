# pa::embree: the one Embree device and triangle-scene wrapper, with the one table of Embree's
# error names, for the picker, the renderer and the transfer. Machinery, so no public header:
# the modules that link it include "embree_scene.hpp".
add_library(pa_embree STATIC embree_scene.cpp)
target_include_directories(pa_embree PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pa_embree PUBLIC pa_headers embree PRIVATE pa_warnings TBB::tbb)
