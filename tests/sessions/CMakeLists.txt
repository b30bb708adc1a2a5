# The session regression suite (docs/regression-suite.md): one ctest per recorded session of
# manifest.json (replay == golden to the tolerance, one CPU == all CPUs), a check of the manifest
# and its coverage, a check that the sessions are what tools/make_sessions.py plans, and the
# property tests of properties.py (one ctest per property).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(PA_SESSIONS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PA_SESSIONS_DIR}/manifest.json)
file(READ ${PA_SESSIONS_DIR}/manifest.json PA_SESSIONS_MANIFEST)
string(JSON PA_SESSIONS_COUNT LENGTH "${PA_SESSIONS_MANIFEST}" sessions)
math(EXPR PA_SESSIONS_LAST "${PA_SESSIONS_COUNT} - 1")
foreach(index RANGE ${PA_SESSIONS_LAST})
  string(JSON name GET "${PA_SESSIONS_MANIFEST}" sessions ${index} name)
  add_test(NAME sessions.golden.${name}
           COMMAND ${Python3_EXECUTABLE} ${PA_SESSIONS_DIR}/run_session.py
                   --exe $<TARGET_FILE:pointanim_host> golden ${name})
  set_tests_properties(sessions.golden.${name} PROPERTIES LABELS "sessions" TIMEOUT 300)
endforeach()

add_test(NAME sessions.manifest
         COMMAND ${Python3_EXECUTABLE} ${PA_SESSIONS_DIR}/run_session.py
                 --exe $<TARGET_FILE:pointanim_host> manifest)
set_tests_properties(sessions.manifest PROPERTIES LABELS "sessions" TIMEOUT 120)

# The committed sessions are what tools/make_sessions.py's plans give with this build.
add_test(NAME sessions.generator_reproduces
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/make_sessions.py
                 --exe $<TARGET_FILE:pointanim_host> --check)
set_tests_properties(sessions.generator_reproduces PROPERTIES LABELS "sessions" TIMEOUT 300)

set(PA_SESSION_PROPERTIES
  grab_moves_by_drag_delta untouched_outside_radius offset_turns_with_rigid_arm
  offset_follows_forearm interpolation_modes_between_keys misses_change_nothing
  stack_weighted_layer_shows_the_brush stack_masked_layer_shows_the_brush stack_mute_and_solo
  stack_undo_across_layers)
foreach(property IN LISTS PA_SESSION_PROPERTIES)
  add_test(NAME sessions.property.${property}
           COMMAND ${Python3_EXECUTABLE} ${PA_SESSIONS_DIR}/properties.py
                   --exe $<TARGET_FILE:pointanim_host> ${property})
  set_tests_properties(sessions.property.${property} PROPERTIES LABELS "sessions" TIMEOUT 300)
endforeach()

# Independent oracles on the real characters (character_properties.py, one ctest per case): rigid
# regions turn their offsets with their fitted rotation, a second stroke on shown offsets moves
# by w * delta, offsets keep their length. rigid_turn.fox_leg does not hold today: the Fox's
# faces are all unwelded, and ten relax passes shrink a lone triangle into rounding noise, so its
# frames swing from frame to frame (issue 13, "small pieces"). It runs marked as a known failure
# (label known_failure): it passes while the property fails and fails once the property holds,
# so that whoever fixes issue 13 removes the mark.
set(PA_CHARACTER_CASES rigid_turn.cesiumman_forearm rigid_turn.fox_leg)
foreach(character IN ITEMS cesiumman fox riggedsimple simpleskin)
  list(APPEND PA_CHARACTER_CASES second_stroke.${character} offset_length.${character})
endforeach()
set(PA_CHARACTER_KNOWN_FAILURES rigid_turn.fox_leg)
foreach(character_case IN LISTS PA_CHARACTER_CASES)
  set(known "")
  set(labels "sessions")
  if(character_case IN_LIST PA_CHARACTER_KNOWN_FAILURES)
    set(known --known-failure "issue 13: small pieces")
    set(labels "sessions;known_failure")
  endif()
  add_test(NAME sessions.character.${character_case}
           COMMAND ${Python3_EXECUTABLE} ${PA_SESSIONS_DIR}/character_properties.py
                   --exe $<TARGET_FILE:pointanim_host> ${known} ${character_case})
  set_tests_properties(sessions.character.${character_case} PROPERTIES LABELS "${labels}" TIMEOUT 300)
endforeach()
