add_library(pa_mesh STATIC topology.cpp adjacency.cpp surface.cpp memory.cpp)
target_link_libraries(pa_mesh PUBLIC pa_headers PRIVATE pa_warnings OpenMeshCore TBB::tbb)
# No fused multiply-add contraction (e.g. under -march=native): the same expression must give
# the same bits in every code path that inlines it (normals here and in tangent_space).
target_compile_options(pa_mesh PRIVATE -ffp-contract=off)
