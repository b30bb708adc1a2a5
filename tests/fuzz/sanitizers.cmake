# Included by the top-level CMakeLists.txt when PA_FUZZ is ON (before any module): every target
# of this build tree is compiled with coverage for libFuzzer plus AddressSanitizer and
# UndefinedBehaviorSanitizer, so a fuzz input that corrupts memory anywhere in the parsers (not
# only in the harness) is reported. Needs clang++ (-DCMAKE_CXX_COMPILER=clang++).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PA_FUZZ needs clang: configure with -DCMAKE_C_COMPILER=clang "
                      "-DCMAKE_CXX_COMPILER=clang++ (Debian packages clang, libclang-rt-14-dev)")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                    -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)
