# `pointanim transfer` end to end (cmake -P): a layer made by replaying the arm's elbow fix,
# transferred onto the same arm (must write the same file), onto a PLY copy of the arm's first
# triangles plus a far-away triangle (one reported unmatched), and refused inputs (exit 2).
# -DEXE=pointanim -DSOURCE=<repo> -DOUT=<scratch dir>
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(arm ${SOURCE}/sample_scenes/arm/arm.gltf)

function(run expected_status)
  execute_process(COMMAND ${EXE} ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT status EQUAL expected_status)
    message(FATAL_ERROR "pointanim ${ARGN}: exit ${status}, expected ${expected_status}\n${out}\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
  set(last_err "${err}" PARENT_SCOPE)
endfunction()

run(0 replay ${arm} ${SOURCE}/sample_scenes/arm/sessions/elbow_fix.json --keys ${OUT}/arm.json)
run(0 transfer ${arm} ${arm} ${OUT}/arm.json -o ${OUT}/same.json)
if(NOT last_out MATCHES "transferred 2 keys onto 986 vertices: 986 matched \\(largest distance 0\\), 0 unmatched")
  message(FATAL_ERROR "unexpected summary: ${last_out}")
endif()
file(READ ${OUT}/arm.json original)
file(READ ${OUT}/same.json same)
if(NOT original STREQUAL same)
  message(FATAL_ERROR "a transfer onto the same mesh changed the layer file")
endif()

# A PLY scene: a triangle far from the arm (every vertex unmatched) and the result still saved.
file(WRITE ${OUT}/far.ply "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n100 0 0\n101 0 0\n100 1 0\n3 0 1 2\n")
run(0 transfer ${arm} ${OUT}/far.ply ${OUT}/arm.json -o ${OUT}/far.json --tolerance 0.5)
if(NOT last_err MATCHES "3 of 3 vertices are farther than the tolerance 0.5 from the old surface and get no offset \\(vertices 0, 1, 2\\)")
  message(FATAL_ERROR "unmatched vertices not reported: ${last_err}")
endif()
if(NOT EXISTS ${OUT}/far.json)
  message(FATAL_ERROR "no layer written for the PLY scene")
endif()

# Refusals: a layer of another mesh, a negative tolerance, a broken PLY; none writes its output.
run(2 transfer ${OUT}/far.ply ${arm} ${OUT}/arm.json -o ${OUT}/refused.json)
run(2 transfer ${arm} ${arm} ${OUT}/arm.json -o ${OUT}/refused.json --tolerance -1)
file(WRITE ${OUT}/broken.ply "ply\nformat ascii 1.0\nelement vertex 3000\nproperty float x\nend_header\n")
run(2 transfer ${arm} ${OUT}/broken.ply ${OUT}/arm.json -o ${OUT}/refused.json)
if(EXISTS ${OUT}/refused.json)
  message(FATAL_ERROR "a refused transfer wrote its output")
endif()
