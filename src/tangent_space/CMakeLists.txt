add_library(pa_tangent_space STATIC bind.cpp frames.cpp)
target_link_libraries(pa_tangent_space PUBLIC pa_headers pa_mesh PRIVATE pa_warnings TBB::tbb)
