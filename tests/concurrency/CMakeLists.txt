# What may run at once on one layer (docs/reliability.md "Concurrency"); also built and run
# under ThreadSanitizer by scripts/ci-sanitizers.sh.
pa_add_test(pa_concurrency_test SOURCES concurrency_test.cpp
            LIBS pa_deformer pa_test_support TBB::tbb)
