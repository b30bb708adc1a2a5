# tests of src/host: end-to-end runs of the real `pointanim` with the real libpointanim.so
# (host_e2e.py, one ctest per case), plus two fake plugins the host must refuse.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

foreach(fake IN ITEMS abi999 incomplete)
  add_library(pa_fake_plugin_${fake} SHARED fake_plugin.c)
  set_target_properties(pa_fake_plugin_${fake} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(pa_fake_plugin_${fake} PRIVATE pa_warnings pa_headers)
endforeach()
target_compile_definitions(pa_fake_plugin_abi999 PRIVATE FAKE_ABI_VERSION=999)
# The incomplete one claims the header's PA_ABI_VERSION (fake_plugin.c).

set(PA_HOST_E2E_CASES
  spec_example replay_is_deterministic bake_matches_replay bake_animation_and_obj_dir
  cache_formats obj_dir
  no_events_is_skinned elbow_fix_sample miss_warns_and_ignores undo_redo_and_delete
  static_obj_scene ortho_camera_replay bad_sessions bad_scenes keys_of_another_topology plugin_problems bad_options
  failed_run_keeps_existing_output interrupted_write_keeps_existing_output info_sample_scenes
  version degenerate_mesh_is_reported oversized_output_is_refused_up_front
  stack_keys_bake_and_info mirror_replay pose_layer_corrects_other_clips)
foreach(case IN LISTS PA_HOST_E2E_CASES)
  add_test(NAME host.${case}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/host_e2e.py
                   --exe $<TARGET_FILE:pointanim_host> --source-dir ${PROJECT_SOURCE_DIR}
                   --fake-plugin-dir ${CMAKE_CURRENT_BINARY_DIR} ${case})
  set_tests_properties(host.${case} PROPERTIES LABELS "host;e2e" TIMEOUT 600)
endforeach()

# A run with several outputs that fails writing a later one keeps every earlier one (the host
# stages all outputs and renames them together: io::AtomicBatch).
add_test(NAME host.interrupted_run_changes_no_other_output
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/host_e2e.py
                 --exe $<TARGET_FILE:pointanim_host> --source-dir ${PROJECT_SOURCE_DIR}
                 --fake-plugin-dir ${CMAKE_CURRENT_BINARY_DIR}
                 interrupted_run_changes_no_other_output)
set_tests_properties(host.interrupted_run_changes_no_other_output PROPERTIES
                     LABELS "host;e2e" TIMEOUT 600)

# The committed sample_scenes/arm must be exactly what pa_make_arm_scene writes today.
add_test(NAME tools.make_arm_scene.reproducible
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:pa_make_arm_scene>
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/arm_regenerated
                 -DCOMMITTED=${PROJECT_SOURCE_DIR}/sample_scenes/arm
                 -P ${PROJECT_SOURCE_DIR}/tools/check_arm_scene.cmake)
set_tests_properties(tools.make_arm_scene.reproducible PROPERTIES LABELS "host;tools")
add_test(NAME tools.make_arm_scene.poses_reproducible
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:pa_make_arm_scene>
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/arm_poses_regenerated -DMODE=--poses
                 -DCOMMITTED=${PROJECT_SOURCE_DIR}/sample_scenes/arm_poses
                 -P ${PROJECT_SOURCE_DIR}/tools/check_arm_scene.cmake)
set_tests_properties(tools.make_arm_scene.poses_reproducible PROPERTIES LABELS "host;tools")

# `pointanim bench` (bench_e2e.py, one ctest per case): fields, counts, thread determinism;
# The scene generator tools/make_bench_scene.cpp too.
foreach(case IN ITEMS json_fields passes_and_range threads_give_the_same_bits animation_and_fps
                      text_output bad_options generated_tube rigged_static_mesh layers)
  add_test(NAME host.bench.${case}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_e2e.py
                   --exe $<TARGET_FILE:pointanim_host> --source-dir ${PROJECT_SOURCE_DIR}
                   --generator $<TARGET_FILE:pa_make_bench_scene> ${case})
  set_tests_properties(host.bench.${case} PROPERTIES LABELS "host;e2e;bench" TIMEOUT 600)
endforeach()

# The frame measurements shared by `pointanim frames-report` and the frame tests.
pa_add_test(pa_host_frames_report_test SOURCES frames_report_test.cpp LIBS pa_host_frames_report)
# Issue 13 on the Fox (three clips) and CesiumMan: jumps, flips, cracks and continuity of the
# layer's frames (label `frames`: it measures the frame method against the issue's limits).
pa_add_test(pa_host_real_character_frames_test SOURCES real_character_frames_test.cpp
            LIBS pa_host_frames_report pa_deformer pa_test_support LABELS frames)

# `pointanim frames-report` (frames_report_e2e.py, one ctest per case): JSON shape and ranges on
# the Fox, animation choice, the table, determinism, bad input.
foreach(case IN ITEMS fox_json animation_by_index_and_name deterministic table bad_input)
  add_test(NAME host.frames_report.${case}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/frames_report_e2e.py
                   --exe $<TARGET_FILE:pointanim_host> --source-dir ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(host.frames_report.${case} PROPERTIES LABELS "host;e2e" TIMEOUT 600)
endforeach()

# The host's X-macro function table (plugin_loader.hpp) lists exactly pointanim.h's functions.
add_test(NAME HostPluginTable.MatchesTheHeader
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plugin_table_agrees.py
                 ${PROJECT_SOURCE_DIR})

# `pointanim export` (export_e2e.py, one ctest per case): the .glb played back by an independent
# glTF player (gltf_playback.py) against bake, the scene's round trip and the bad-input cases.
foreach(case IN ITEMS arm_matches_bake tighter_tolerance_adds_targets
                      stack_with_weights_and_step_layer cesium_man_matches_bake
                      fox_every_clip_matches_bake chosen_clip_only existing_morph_targets_are_kept
                      two_primitives_match_bake blender_reexport_and_simple_skin_match_bake
                      pose_layer_matches_bake pose_layer_other_clip_only pose_and_time_layers
                      bad_input)
  add_test(NAME host.export.${case}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/export_e2e.py
                   --exe $<TARGET_FILE:pointanim_host> --source-dir ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(host.export.${case} PROPERTIES LABELS "host;e2e;export" TIMEOUT 900)
endforeach()
# The Khronos glTF validator (npm gltf-validator, installed into the build folder) on every
# exported file: no errors. Skipped (exit 77, listed by scripts/test.sh) only when the npm
# registry cannot be reached.
add_test(NAME host.export.khronos_validator
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_validator_e2e.py
                 --exe $<TARGET_FILE:pointanim_host> --source-dir ${PROJECT_SOURCE_DIR}
                 --cache ${PROJECT_BINARY_DIR}/gltf-validator)
set_tests_properties(host.export.khronos_validator PROPERTIES LABELS "host;e2e;export"
                     TIMEOUT 1200 SKIP_RETURN_CODE 77)
