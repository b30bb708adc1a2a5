# libpointanim.so: the plugin hosts dlopen. Exports only the C ABI (hidden visibility elsewhere).
add_library(pointanim_plugin SHARED abi_library.cpp abi_layer.cpp abi_picker.cpp abi_pose.cpp
            abi_stack.cpp abi_transfer.cpp abi_export.cpp)
set_target_properties(pointanim_plugin PROPERTIES
  OUTPUT_NAME pointanim
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(pointanim_plugin PRIVATE PA_BUILDING_PLUGIN
  PA_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(pointanim_plugin PRIVATE pa_warnings pa_deformer pa_picker pa_transfer pa_export pa_io)
target_link_options(pointanim_plugin PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL)
