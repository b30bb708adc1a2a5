include(GoogleTest)

# pa_add_test(NAME SOURCES... LIBS ...): one gtest executable per module test file.
function(pa_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE pa_warnings ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(support)
add_subdirectory(mesh)
add_subdirectory(spline)
add_subdirectory(tangent_space)
add_subdirectory(deformer)
add_subdirectory(armature_picker)
add_subdirectory(render)
add_subdirectory(io)
add_subdirectory(plugin)
add_subdirectory(host)
add_subdirectory(blender)
add_subdirectory(sessions)
