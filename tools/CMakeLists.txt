# Small programs: the README's example and the sample-scene generator.

# pa_make_arm_scene OUT_DIR: the generated two-bone arm (sample_scenes/arm/), see docs/sample-scenes.md.
add_executable(pa_make_arm_scene make_arm_scene.cpp)
set_target_properties(pa_make_arm_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(pa_make_arm_scene PRIVATE pa_warnings pa_headers pa_io nlohmann_json::nlohmann_json)

# The committed scene must be exactly what the generator writes today.
if(PA_BUILD_TESTS)
  add_test(NAME tools.make_arm_scene.reproducible
           COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:pa_make_arm_scene>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/arm_regenerated
                   -DCOMMITTED=${PROJECT_SOURCE_DIR}/sample_scenes/arm
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_arm_scene.cmake)
endif()
