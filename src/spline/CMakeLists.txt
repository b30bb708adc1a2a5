add_library(pa_spline STATIC sparse_offsets.cpp key_track.cpp interpolation.cpp)
target_link_libraries(pa_spline PUBLIC pa_headers PRIVATE pa_warnings)
