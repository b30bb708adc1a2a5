# The frame measurements (flips, jumps, weld gaps) shared by `pointanim frames-report` and the
# frame tests: pa_io and glm only, frames come from a callback (never the plugin or the core).
add_library(pa_host_frames_report STATIC frames_report.cpp)
target_include_directories(pa_host_frames_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pa_host_frames_report PUBLIC pa_headers pa_io PRIVATE pa_warnings)

# The reference host: reaches the plugin only through dlopen + pointanim.h (never links it).
add_executable(pointanim_host main.cpp commands.cpp scene_commands.cpp plugin_loader.cpp plugin_handles.cpp
               animated_scene.cpp replay.cpp frame_outputs.cpp progress.cpp transfer_command.cpp
               render_command.cpp bench_command.cpp frames_report_command.cpp export_command.cpp)
set_target_properties(pointanim_host PROPERTIES
  OUTPUT_NAME pointanim
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(pointanim_host PRIVATE PA_HOST_VERSION="${PROJECT_VERSION}")
target_link_libraries(pointanim_host PRIVATE pa_warnings pa_headers pa_io pa_render
                      pa_host_frames_report CLI11::CLI11 nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS})
add_dependencies(pointanim_host pointanim_plugin)
