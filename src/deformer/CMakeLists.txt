add_library(pa_deformer STATIC layer.cpp layer_edit.cpp layer_file.cpp layer_mirror.cpp layer_pose.cpp
            layer_replace.cpp layer_stack.cpp)
target_link_libraries(pa_deformer PUBLIC pa_headers pa_mesh pa_spline pa_tangent_space
                      PRIVATE pa_warnings TBB::tbb nlohmann_json::nlohmann_json)
