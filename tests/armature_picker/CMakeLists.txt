# tests of src/armature_picker
pa_add_test(pa_picker_brush_test SOURCES brush_test.cpp LIBS pa_picker pa_test_support)
pa_add_test(pa_picker_picker_test SOURCES picker_test.cpp LIBS pa_picker pa_test_support)
