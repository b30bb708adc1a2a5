add_library(pa_picker STATIC picker.cpp brush.cpp triangle_bvh.cpp)
target_link_libraries(pa_picker PUBLIC pa_headers pa_mesh pa_camera PRIVATE pa_warnings pa_embree)
