add_library(pa_spline STATIC key_track.cpp)
target_link_libraries(pa_spline PUBLIC pa_headers PRIVATE pa_warnings)
