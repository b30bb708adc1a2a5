add_library(pa_io STATIC atomic_file.cpp json_depth.cpp gltf_accessor.cpp gltf_scene.cpp obj_scene.cpp ply_scene.cpp scene.cpp
            animation.cpp skinning.cpp cache.cpp session.cpp)
target_link_libraries(pa_io PUBLIC pa_headers pa_camera PRIVATE pa_warnings TinyGLTF::TinyGLTF
                      nlohmann_json::nlohmann_json TBB::tbb)
