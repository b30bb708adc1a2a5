add_library(pa_picker STATIC camera.cpp picker.cpp brush.cpp triangle_bvh.cpp embree_error.cpp)
target_link_libraries(pa_picker PUBLIC pa_headers pa_mesh PRIVATE pa_warnings embree)
