add_library(pa_tangent_space STATIC bind.cpp relax.cpp region.cpp frames.cpp weld.cpp
    patch_field.cpp)
    target_link_libraries(pa_tangent_space PUBLIC pa_headers pa_mesh PRIVATE pa_warnings TBB::tbb)
# Same bits as mesh::vertex_normals and across builds: no fused multiply-add contraction.
target_compile_options(pa_tangent_space PRIVATE -ffp-contract=off)
# The bind's mesh-sized arrays use src/mesh's private storage helpers (mesh/memory.hpp).
target_include_directories(pa_tangent_space PRIVATE ${PROJECT_SOURCE_DIR}/src)
