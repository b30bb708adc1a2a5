# Regenerates the arm scene into OUT and compares it byte for byte with the committed COMMITTED.
# With -DMODE=--poses: the arm with shared poses (sample_scenes/arm_poses) instead.
file(REMOVE_RECURSE "${OUT}")
if(MODE STREQUAL "--poses")
  set(files arm_poses.gltf sessions/elbow_pose_fix.json)
  execute_process(COMMAND "${GENERATOR}" --poses "${OUT}" RESULT_VARIABLE status)
else()
  set(files arm.gltf sessions/elbow_fix.json)
  execute_process(COMMAND "${GENERATOR}" "${OUT}" RESULT_VARIABLE status)
endif()
if(NOT status EQUAL 0)
  message(FATAL_ERROR "pa_make_arm_scene failed with status ${status}")
endif()
foreach(file IN LISTS files)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${OUT}/${file}" "${COMMITTED}/${file}"
                  RESULT_VARIABLE different)
  if(NOT different EQUAL 0)
    message(FATAL_ERROR "${COMMITTED}/${file} differs from a fresh pa_make_arm_scene run "
                        "(${OUT}/${file}); regenerate it: pa_make_arm_scene ${MODE} ${COMMITTED}")
  endif()
endforeach()
