# tests of src/tangent_space
pa_add_test(tangent_space_bind_test SOURCES bind_test.cpp LIBS pa_tangent_space pa_test_support)
pa_add_test(tangent_space_frames_test SOURCES frames_test.cpp allocation_counter.cpp
            LIBS pa_tangent_space pa_test_support TBB::tbb)
pa_add_test(tangent_space_region_test SOURCES region_test.cpp allocation_counter.cpp
            LIBS pa_tangent_space pa_test_support TBB::tbb)
pa_add_test(tangent_space_simd_test SOURCES simd_test.cpp LIBS pa_tangent_space pa_test_support)
pa_add_test(tangent_space_runs_test SOURCES runs_test.cpp LIBS pa_tangent_space pa_test_support)
pa_add_test(tangent_space_guard_test SOURCES guard_test.cpp LIBS pa_tangent_space pa_test_support
            TBB::tbb)
# The run checks and the runs test read the module's private runs.hpp, the simd test relax.hpp.
foreach(test tangent_space_runs_test tangent_space_bind_test tangent_space_region_test
        tangent_space_simd_test tangent_space_guard_test)
  target_include_directories(${test} PRIVATE ${PROJECT_SOURCE_DIR}/src/tangent_space)
endforeach()
