# Google Benchmark targets (never timed assertions in tests).

# Layer bind/evaluate on generated tubes (mesh generators from tests/support).
if(TARGET pa_test_support)
  add_executable(pa_bench_layer layer_bench.cpp)
  target_link_libraries(pa_bench_layer PRIVATE pa_warnings pa_deformer pa_test_support
                        benchmark::benchmark)
else()
  message(STATUS "pa_bench_layer needs PA_BUILD_TESTS=ON (it uses pa_test_support)")
endif()

# Picker BVH build, refit, pick and stroke on 10k/100k/1M-triangle grids.
if(TARGET pa_test_support)
  add_executable(pa_bench_picker picker_bench.cpp)
  target_link_libraries(pa_bench_picker PRIVATE pa_warnings pa_picker pa_test_support
                        benchmark::benchmark)
else()
  message(STATUS "pa_bench_picker needs PA_BUILD_TESTS=ON (it uses pa_test_support)")
endif()
