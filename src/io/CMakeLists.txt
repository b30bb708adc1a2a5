add_library(pa_io STATIC atomic_file.cpp json_depth.cpp gltf_accessor.cpp gltf_scene.cpp obj_scene.cpp ply_scene.cpp scene.cpp
            animation.cpp skinning.cpp blend_skin_wide.cpp cache.cpp session.cpp)
target_link_libraries(pa_io PUBLIC pa_headers pa_camera PRIVATE pa_warnings TinyGLTF::TinyGLTF
                      nlohmann_json::nlohmann_json TBB::tbb)
# blend_skin's AVX2 loop is the one file built for AVX2 (without FMA, so the same bits as the
# scalar loop); it runs only where the processor has it (detail::wide_blend_skin_enabled).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(blend_skin_wide.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
endif()
