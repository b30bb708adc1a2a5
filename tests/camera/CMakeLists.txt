# tests of src/camera
pa_add_test(pa_camera_test SOURCES camera_test.cpp LIBS pa_camera pa_test_support)
