add_library(pa_tangent_space STATIC bind.cpp relax.cpp region.cpp frames.cpp weld.cpp
    patch_field.cpp guard_wide.cpp)
    target_link_libraries(pa_tangent_space PUBLIC pa_headers pa_mesh PRIVATE pa_warnings TBB::tbb)
# Same bits as mesh::vertex_normals and across builds: no fused multiply-add contraction.
target_compile_options(pa_tangent_space PRIVATE -ffp-contract=off)
# The eight-lane guard is the one file built for AVX2 (without FMA); it runs only where the
# processor has it (detail::wide_simd_enabled).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(guard_wide.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
endif()
# The bind's mesh-sized arrays use src/mesh's private storage helpers (mesh/memory.hpp).
target_include_directories(pa_tangent_space PRIVATE ${PROJECT_SOURCE_DIR}/src)
