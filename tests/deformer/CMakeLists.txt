# tests of src/deformer
pa_add_test(pa_deformer_layer_test SOURCES layer_test.cpp LIBS pa_deformer pa_test_support TBB::tbb)
pa_add_test(pa_deformer_layer_edit_test SOURCES layer_edit_test.cpp LIBS pa_deformer pa_test_support)
pa_add_test(pa_deformer_layer_stack_test SOURCES layer_stack_test.cpp LIBS pa_deformer pa_test_support)
pa_add_test(pa_deformer_layer_mirror_test SOURCES layer_mirror_test.cpp LIBS pa_deformer pa_test_support)
pa_add_test(pa_deformer_layer_file_test SOURCES layer_file_test.cpp
            LIBS pa_deformer pa_test_support nlohmann_json::nlohmann_json)
pa_add_test(pa_deformer_sparse_evaluate_test SOURCES sparse_evaluate_test.cpp
            LIBS pa_deformer pa_test_support TBB::tbb)
# The fold sweep of issue 13 (label `frames`: it measures the frame method against the issue's
# limits; `ctest -L frames` prints the tables).
pa_add_test(pa_deformer_fold_sweep_test SOURCES fold_sweep_test.cpp
            LIBS pa_deformer pa_test_support pa_host_frames_report LABELS frames)
# The sparse-evaluation test switches the layer's private frame path (src/deformer/frame_path.hpp).
target_include_directories(pa_deformer_sparse_evaluate_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
pa_add_test(pa_deformer_layer_pose_test SOURCES layer_pose_test.cpp
            LIBS pa_deformer pa_test_support nlohmann_json::nlohmann_json)
