# libFuzzer targets (configure with -DPA_FUZZ=ON and clang++; scripts/ci-sanitizers.sh runs them
# for a bounded time on the seed corpora in corpus/<name>/). Each target feeds one reader
# arbitrary bytes; any crash, leak or sanitizer report fails the run, a refused input
# (an exception of the reader's documented type) is the expected outcome.
# Without PA_FUZZ (the normal test tree, any compiler) each target is linked instead with
# replay_main.cpp and run by ctest over its seed corpus, so the corpus, including inputs that once
# crashed a reader, is checked in every build. The seeds are corpus/<name>/ (the hand-made ones
# written by make_seeds.py) plus the real inputs of the repository named by SEEDS (sample scenes,
# recorded sessions), read where they live; scripts/ci-sanitizers.sh copies the same into the
# fuzzers' scratch corpora. Inputs of known/<name>/ break the target's promise today: each has a
# ctest fuzz_known.<name>.<file> that passes while the target still fails on it.
function(pa_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS;SEEDS" ${ARGN})
  if(PA_FUZZ)
    add_executable(pa_fuzz_${name} fuzz_${name}.cpp)
    target_link_options(pa_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(pa_fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*)
    set(real_seeds "")
    if(ARG_SEEDS)
      file(GLOB real_seeds CONFIGURE_DEPENDS ${ARG_SEEDS})
    endif()
    add_test(NAME fuzz_corpus.${name} COMMAND pa_fuzz_${name} ${seeds} ${real_seeds})
    file(GLOB known CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/known/${name}/*)
    # Known inputs may fail by asking for huge allocations: capped (see expect_failure.cmake).
    set(limit "")
    find_program(PA_PRLIMIT prlimit)
    if(PA_PRLIMIT AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize=(address|thread)")
      set(limit "-DLIMIT=${PA_PRLIMIT};--as=8589934592")
    endif()
    foreach(input IN LISTS known)
      get_filename_component(input_name ${input} NAME)
      add_test(NAME fuzz_known.${name}.${input_name}
               COMMAND ${CMAKE_COMMAND} -DTARGET=$<TARGET_FILE:pa_fuzz_${name}> -DINPUT=${input}
                       "${limit}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
      set_tests_properties(fuzz_known.${name}.${input_name} PROPERTIES LABELS known_failure
        ENVIRONMENT "ASAN_OPTIONS=max_allocation_size_mb=2048:detect_leaks=0")
    endforeach()
  endif()
  target_link_libraries(pa_fuzz_${name} PRIVATE pa_warnings ${ARG_LIBS})
  set_target_properties(pa_fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                   ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

set(sources ${PROJECT_SOURCE_DIR})
pa_add_fuzzer(session LIBS pa_io
              SEEDS ${sources}/sample_scenes/*/sessions/*.json
                    ${sources}/tests/sessions/sessions/*.json
                    ${sources}/tests/data/spec_example/*_keys.json)
pa_add_fuzzer(layer LIBS pa_deformer pa_mesh nlohmann_json::nlohmann_json)
pa_add_fuzzer(gltf LIBS pa_io
              SEEDS ${sources}/sample_scenes/*/*.gltf ${sources}/sample_scenes/*/*.glb
                    ${sources}/tests/data/spec_example/*.gltf)
pa_add_fuzzer(mesh LIBS pa_io)

if(NOT PA_FUZZ)
  # The committed hand-made seeds are what make_seeds.py writes.
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME fuzz_seeds.reproducible
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.py --check)
endif()
