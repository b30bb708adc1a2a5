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
  offset_follows_forearm interpolation_modes_between_keys misses_change_nothing)
foreach(property IN LISTS PA_SESSION_PROPERTIES)
  add_test(NAME sessions.property.${property}
           COMMAND ${Python3_EXECUTABLE} ${PA_SESSIONS_DIR}/properties.py
                   --exe $<TARGET_FILE:pointanim_host> ${property})
  set_tests_properties(sessions.property.${property} PROPERTIES LABELS "sessions" TIMEOUT 300)
endforeach()
