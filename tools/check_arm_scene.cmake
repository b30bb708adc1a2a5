# Regenerates the arm scene into OUT and compares it byte for byte with the committed COMMITTED.
file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND "${GENERATOR}" "${OUT}" RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "pa_make_arm_scene failed with status ${status}")
endif()
foreach(file arm.gltf sessions/elbow_fix.json)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${OUT}/${file}" "${COMMITTED}/${file}"
                  RESULT_VARIABLE different)
  if(NOT different EQUAL 0)
    message(FATAL_ERROR "${COMMITTED}/${file} differs from a fresh pa_make_arm_scene run "
                        "(${OUT}/${file}); regenerate it: pa_make_arm_scene sample_scenes/arm")
  endif()
endforeach()
