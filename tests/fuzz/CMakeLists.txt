# libFuzzer targets (configure with -DPA_FUZZ=ON and clang++; scripts/ci-sanitizers.sh runs them
# for a bounded time on the seed corpora in corpus/<name>/). Each target feeds one reader
# arbitrary bytes; any crash, leak or sanitizer report fails the run, a refused input
# (an exception of the reader's documented type) is the expected outcome.
# Without PA_FUZZ (the normal test tree, any compiler) each target is linked instead with
# replay_main.cpp and run by ctest over its seed corpus, so the corpus, including inputs that once
# crashed a reader, is checked in every build.
function(pa_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  if(PA_FUZZ)
    add_executable(pa_fuzz_${name} fuzz_${name}.cpp)
    target_link_options(pa_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(pa_fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*)
    add_test(NAME fuzz_corpus.${name} COMMAND pa_fuzz_${name} ${seeds})
  endif()
  target_link_libraries(pa_fuzz_${name} PRIVATE pa_warnings ${ARG_LIBS})
  set_target_properties(pa_fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                   ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

pa_add_fuzzer(session LIBS pa_io)
pa_add_fuzzer(layer LIBS pa_deformer pa_mesh nlohmann_json::nlohmann_json)
pa_add_fuzzer(gltf LIBS pa_io)
pa_add_fuzzer(mesh LIBS pa_io)
