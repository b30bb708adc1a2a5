include(GoogleTest)

# pa_add_test(NAME SOURCES... LIBS ... [LABELS ...] [OPEN PATTERN]): one gtest executable per
# module test file. LABELS become ctest labels of every test it holds (`ctest -L frames`), except
# the tests matching the gtest filter PATTERN, labelled `open` instead: checks of an open issue
# that still fail, left out of scripts/test.sh's verdict and reported apart (`ctest -L open`).
function(pa_add_test name)
  cmake_parse_arguments(ARG "" "OPEN" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE pa_warnings ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARG_OPEN)
    # One label each: a list value does not survive gtest_discover_tests' PROPERTIES.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_OPEN}"
                         PROPERTIES LABELS open)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_OPEN}"
                         PROPERTIES LABELS "${ARG_LABELS}")
  elseif(ARG_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(support)
add_subdirectory(mesh)
add_subdirectory(spline)
add_subdirectory(tangent_space)
add_subdirectory(deformer)
add_subdirectory(camera)
add_subdirectory(armature_picker)
add_subdirectory(render)
add_subdirectory(io)
add_subdirectory(plugin)
add_subdirectory(host)
add_subdirectory(blender)
add_subdirectory(sessions)
add_subdirectory(concurrency)
add_subdirectory(transfer)
# The fuzz targets replayed over their seed corpora (a PA_FUZZ tree builds them for libFuzzer).
if(NOT PA_FUZZ)
  add_subdirectory(fuzz)
endif()
