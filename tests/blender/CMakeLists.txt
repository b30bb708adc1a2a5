# The Blender add-on's tests: headless Blender (blender -b --factory-startup) runs each
# test_*.py with the add-on from hosts/blender, the plugin and the reference host of this build.
# Registered only when `blender` is on PATH (scripts/install-deps.sh --blender installs it).

# The add-on zip (target pointanim_blender_addon, PA_BLENDER_ADDON_ZIP) comes from the root
# CMakeLists.txt, so a build with the tests off produces it too.

# pa_add_skipped_test(NAME REASON): a test that only says why its suite cannot run, and reports
# itself as skipped (exit 77): the reason is in its output and in scripts/test.sh's list of
# skipped tests, and a CI run that requires the label fails on it (tests/check_ctest_run.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
function(pa_add_skipped_test name reason)
  add_test(NAME ${name}
           COMMAND ${Python3_EXECUTABLE} -c "print('SKIPPED: ' + '${reason}'); raise SystemExit(77)")
  set_tests_properties(${name} PROPERTIES LABELS blender SKIP_RETURN_CODE 77)
endfunction()

find_program(PA_BLENDER_EXECUTABLE blender)
if(NOT PA_BLENDER_EXECUTABLE)
  set(reason "no blender on PATH at configure time: the Blender add-on tests are not registered \
(install it with scripts/install-deps.sh --blender, which scripts/test.sh runs unless PA_SKIP_BLENDER=1)")
  message(WARNING "Blender add-on tests SKIPPED: ${reason}")
  pa_add_skipped_test(blender.unavailable "${reason}")
  return()
endif()
message(STATUS "Blender add-on tests: ${PA_BLENDER_EXECUTABLE}")

# pa_add_blender_test(NAME SCRIPT [ENVIRONMENT ...])
function(pa_add_blender_test name script)
  cmake_parse_arguments(ARG "" "" "ENVIRONMENT" ${ARGN})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  add_test(NAME blender.${name}
           COMMAND ${CMAKE_COMMAND} -E env ${ARG_ENVIRONMENT}
                   ${PA_BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/${script} --
                   --plugin $<TARGET_FILE:pointanim_plugin> --host $<TARGET_FILE:pointanim_host>
                   --source ${PROJECT_SOURCE_DIR} --work ${work} --zip ${PA_BLENDER_ADDON_ZIP})
  set_tests_properties(blender.${name} PROPERTIES LABELS blender TIMEOUT 300)
endfunction()

pa_add_blender_test(abi_binding test_abi_binding.py)
pa_add_blender_test(replay_bake test_replay_bake.py)
pa_add_blender_test(plugin_skin test_plugin_skin.py)
pa_add_blender_test(spec_example test_spec_example.py)
pa_add_blender_test(save_reopen test_save_reopen.py)
pa_add_blender_test(transfer test_transfer.py)
pa_add_blender_test(viewport_stroke test_viewport_stroke.py)
pa_add_blender_test(errors test_errors.py)
pa_add_blender_test(ui_draw test_ui_draw.py)
pa_add_blender_test(farm_render test_farm_render.py)
pa_add_blender_test(timeline_keys test_timeline_keys.py)
pa_add_blender_test(sculpt_habits test_sculpt_habits.py)
pa_add_blender_test(ortho_pose test_ortho_pose.py)
pa_add_blender_test(onion_skin test_onion_skin.py)
pa_add_blender_test(mask_display test_mask_display.py)
pa_add_blender_test(stack_replay test_stack_replay.py)
pa_add_blender_test(output_refresh test_output_refresh.py)
pa_add_blender_test(pose_layers test_pose_layers.py)
pa_add_blender_test(export_gltf test_export_gltf.py)
pa_add_blender_test(export_blender_made test_export_blender_made.py)
pa_add_blender_test(addon_zip test_addon_zip.py
                    ENVIRONMENT BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/addon_zip/user_scripts)

# The modal operator through Blender's real event loop: a window on a virtual X display and
# Window.event_simulate (needs the Debian packages xvfb and xauth; software OpenGL is enough).
find_program(PA_XVFB_RUN xvfb-run)
if(PA_XVFB_RUN)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/ui_modal)
  add_test(NAME blender.ui_modal
           COMMAND ${PA_XVFB_RUN} -a -s "-screen 0 1280x800x24"
                   ${PA_BLENDER_EXECUTABLE} --factory-startup --enable-event-simulate
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/test_ui_modal.py --
                   --plugin $<TARGET_FILE:pointanim_plugin> --host $<TARGET_FILE:pointanim_host>
                   --source ${PROJECT_SOURCE_DIR} --work ${work})
  set_tests_properties(blender.ui_modal PROPERTIES LABELS blender TIMEOUT 300)
  # What the viewport draws after frame changes, by the in-place route and by the tag route.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/viewport_refresh)
  add_test(NAME blender.viewport_refresh
           COMMAND ${PA_XVFB_RUN} -a -s "-screen 0 1280x800x24"
                   ${PA_BLENDER_EXECUTABLE} --factory-startup
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/test_viewport_refresh.py --
                   --plugin $<TARGET_FILE:pointanim_plugin> --host $<TARGET_FILE:pointanim_host>
                   --source ${PROJECT_SOURCE_DIR} --work ${work})
  set_tests_properties(blender.viewport_refresh PROPERTIES LABELS blender TIMEOUT 300)
  # The add-on from the zip, enabled in a user configuration's preferences, in a window.
  pa_add_blender_test(ui_habits test_ui_habits.py ENVIRONMENT PA_XVFB_RUN=${PA_XVFB_RUN})
else()
  set(reason "no xvfb-run on PATH at configure time (apt-get install xvfb xauth): the modal \
operator is not tested through the event loop; the headless stroke tests still run")
  message(WARNING "Blender test blender.ui_modal SKIPPED: ${reason}")
  pa_add_skipped_test(blender.ui_modal "${reason}")
  pa_add_skipped_test(blender.ui_habits "${reason}")
  pa_add_skipped_test(blender.viewport_refresh "${reason}")
endif()
