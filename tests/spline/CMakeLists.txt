# tests of src/spline
pa_add_test(pa_spline_sparse_offsets_test SOURCES sparse_offsets_test.cpp LIBS pa_spline)
pa_add_test(pa_spline_key_track_test SOURCES key_track_test.cpp LIBS pa_spline)
pa_add_test(pa_spline_interpolation_test SOURCES interpolation_test.cpp LIBS pa_spline)
