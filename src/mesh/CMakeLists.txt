add_library(pa_mesh STATIC topology.cpp adjacency.cpp surface.cpp)
target_link_libraries(pa_mesh PUBLIC pa_headers PRIVATE pa_warnings OpenMeshCore TBB::tbb)
