# Runs a fuzz target (its ctest replay build) on one input of tests/fuzz/known/ and passes only
# while the target still fails on it (a trap, a crash, an uncaught exception), so that the
# input moves into the corpus once its bug is fixed. -DTARGET=... -DINPUT=... [-DLIMIT=...]
# LIMIT (a ;-list) prefixes the command: prlimit's address-space cap, so that an input whose bug
# is a huge allocation fails fast instead of touching tens of GiB on a large machine (ASan builds
# cap allocations through ASAN_OPTIONS instead: their shadow memory needs the address space).
execute_process(COMMAND ${LIMIT} ${TARGET} ${INPUT} RESULT_VARIABLE result OUTPUT_QUIET
                ERROR_VARIABLE errors)
if(result STREQUAL "0")
  message(FATAL_ERROR "${INPUT}: ${TARGET} now accepts this known failure: move it into "
                      "tests/fuzz/corpus/ (delete it from KNOWN in tests/fuzz/make_seeds.py)")
endif()
string(STRIP "${errors}" errors)
string(SUBSTRING "${errors}" 0 300 errors)
message(STATUS "KNOWN FAILURE (tests/fuzz/known/README.md): ${INPUT}: ${result} ${errors}")
