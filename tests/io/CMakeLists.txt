# tests of src/io
foreach(name atomic_file gltf_scene obj_scene ply_scene animation skinning cache session)
  pa_add_test(io_${name}_test SOURCES ${name}_test.cpp LIBS pa_io nlohmann_json::nlohmann_json TBB::tbb)
endforeach()
