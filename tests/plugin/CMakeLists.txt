# tests of src/plugin

# The layer half of the C ABI, driven from C11 through pointanim.h alone.
add_executable(pa_plugin_c_abi_test c_abi_test.c)
target_include_directories(pa_plugin_c_abi_test PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(pa_plugin_c_abi_test PRIVATE pa_warnings pointanim_plugin m)
target_compile_definitions(pa_plugin_c_abi_test PRIVATE
  PA_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}" PA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(pa_plugin_c_abi_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF)
add_test(NAME PluginCAbi.LayerCalls COMMAND pa_plugin_c_abi_test)

# libpointanim.so exports exactly the functions of pointanim.h.
add_test(NAME PluginExports.OnlyTheCAbi
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIBRARY=$<TARGET_FILE:pointanim_plugin>
                 -DHEADER=${PROJECT_SOURCE_DIR}/include/pointanim/pointanim.h
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)

# The picker half of the C ABI (pa_picker_*, pa_layer_apply_stroke), driven as a host does.
pa_add_test(pa_plugin_picker_abi_test SOURCES picker_abi_test.cpp
            LIBS pointanim_plugin pa_headers pa_test_support)

# pa_set_thread_count / pa_thread_count / pa_layer_memory (docs/performance.md).
pa_add_test(pa_plugin_performance_abi_test SOURCES performance_abi_test.cpp
            LIBS pointanim_plugin pa_headers pa_test_support TBB::tbb)

# One name table per enum: pointanim.h, include/pointanim/names.hpp and the Blender add-on's
# binding and menus agree (a plain Python check; Blender is not needed).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME PluginNames.TableHeaderAndAddonAgree
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/names_agree.py ${PROJECT_SOURCE_DIR})
