# tests of src/io
foreach(name atomic_file gltf_scene obj_scene ply_scene animation skinning cache session)
  pa_add_test(io_${name}_test SOURCES ${name}_test.cpp LIBS pa_io nlohmann_json::nlohmann_json TBB::tbb)
endforeach()
# The blend_skin test switches between its loops through the module's private blend_skin_wide.hpp.
pa_add_test(io_blend_skin_test SOURCES blend_skin_test.cpp LIBS pa_io TBB::tbb)
target_include_directories(io_blend_skin_test PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
