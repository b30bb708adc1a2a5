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

# One smoke run of each benchmark in the test suite (scripts/test.sh, hence CI): the smallest size
# only, each benchmark for a hundredth of a second, so that the targets keep building, starting
# and running to the end; no timing is checked (speed is measured by running them by hand,
# docs/performance.md). A benchmark that reports an error (SkipWithError) fails the smoke run, and
# so does a filter that matches nothing (which the benchmark library takes as success).
if(PA_BUILD_TESTS)
  foreach(bench IN ITEMS layer picker)
    if(TARGET pa_bench_${bench})
      add_test(NAME bench.smoke.${bench}
               COMMAND pa_bench_${bench} --benchmark_filter=/10000/ --benchmark_min_time=0.01)
      set_tests_properties(bench.smoke.${bench} PROPERTIES LABELS "bench;smoke" TIMEOUT 300
                           FAIL_REGULAR_EXPRESSION "ERROR OCCURRED;Failed to match any benchmarks")
    endif()
  endforeach()
endif()
