# tests of src/render (pa_render).
foreach(name IN ITEMS image text png camera raycast heat layout trail axes)
  pa_add_test(render_${name}_test SOURCES ${name}_test.cpp LIBS pa_render pa_io pa_test_support)
endforeach()
