# tests of src/render (pa_render) and of the host's `render` command (render_command_test runs
# the real `pointanim` and plugin on the sample arm).
foreach(name IN ITEMS image text png camera raycast heat layout trail axes)
  pa_add_test(render_${name}_test SOURCES ${name}_test.cpp LIBS pa_render pa_io pa_test_support)
endforeach()

pa_add_test(render_command_test SOURCES render_command_test.cpp LIBS pa_render pa_io)
target_compile_definitions(render_command_test PRIVATE PA_HOST_EXE="$<TARGET_FILE:pointanim_host>")
add_dependencies(render_command_test pointanim_host pointanim_plugin)
