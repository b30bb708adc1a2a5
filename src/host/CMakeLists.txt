# The reference host: reaches the plugin only through dlopen + pointanim.h.
add_executable(pointanim_host main.cpp plugin_loader.cpp replay.cpp)
set_target_properties(pointanim_host PROPERTIES
  OUTPUT_NAME pointanim
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(pointanim_host PRIVATE pa_warnings pa_headers pa_io CLI11::CLI11 ${CMAKE_DL_LIBS})
add_dependencies(pointanim_host pointanim_plugin)
