# pa_test_support: mesh generators shared by the tests and benchmarks (#include "test_meshes.hpp").
add_library(pa_test_support STATIC test_meshes.cpp)
target_include_directories(pa_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pa_test_support PUBLIC pa_headers pa_mesh PRIVATE pa_warnings)

pa_add_test(test_meshes_test SOURCES test_meshes_test.cpp LIBS pa_test_support)
