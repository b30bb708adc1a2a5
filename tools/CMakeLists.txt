# Small programs: the README's example and the sample-scene generators.

# pa_gltf_writer: the skinned-glTF writing both generators share (gltf_writer.hpp).
add_library(pa_gltf_writer STATIC gltf_writer.cpp)
target_link_libraries(pa_gltf_writer PUBLIC nlohmann_json::nlohmann_json PRIVATE pa_warnings)

# pa_make_arm_scene OUT_DIR: the generated two-bone arm (sample_scenes/arm/), see docs/sample-scenes.md.
add_executable(pa_make_arm_scene make_arm_scene.cpp)
set_target_properties(pa_make_arm_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(pa_make_arm_scene PRIVATE pa_warnings pa_headers pa_io pa_camera pa_gltf_writer)

# Its reproducibility test (tools.make_arm_scene.reproducible, check_arm_scene.cmake) is
# registered in tests/host/CMakeLists.txt: this folder is added before enable_testing().

# pa_make_bench_scene tube|rig ...: large skinned .glb scenes for `pointanim bench` and
# scripts/bench_vs_blender.sh (docs/performance.md). Its test is in tests/host/CMakeLists.txt.
add_executable(pa_make_bench_scene make_bench_scene.cpp)
set_target_properties(pa_make_bench_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(pa_make_bench_scene PRIVATE pa_warnings pa_headers pa_io pa_gltf_writer
                      CLI11::CLI11)
