cmake_minimum_required(VERSION 3.20)
project(PointAnimation VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PA_BUILD_TESTS "Build the test suite" ON)
option(PA_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(PA_WERROR "Treat warnings as errors" OFF)
option(PA_FUZZ "Build the libFuzzer targets of tests/fuzz (clang++, ASan+UBSan everywhere)" OFF)

# Every dependency comes from a Debian 12 package (scripts/install-deps.sh).
find_package(glm 0.9.9 REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(OpenMesh REQUIRED) # Debian ships no version file: no version here
find_package(TBB 2021 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(TinyGLTF 2.7 REQUIRED)
find_package(CLI11 2.1 REQUIRED)

# Warnings for our own targets only (not for third-party headers).
add_library(pa_warnings INTERFACE)
target_compile_options(pa_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>
  $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Wpedantic>
  $<$<BOOL:${PA_WERROR}>:-Werror>)

# Everything we write is compiled with hidden visibility; only the C ABI is exported.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

# Public headers (include/pointanim/) are seen as <pointanim/...>.
add_library(pa_headers INTERFACE)
target_include_directories(pa_headers INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(pa_headers INTERFACE glm::glm)
target_compile_definitions(pa_headers INTERFACE GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)

if(PA_FUZZ)
  include(tests/fuzz/sanitizers.cmake)
endif()

# Modules, in dependency order (see docs/architecture.md).
add_subdirectory(src/mesh)
add_subdirectory(src/camera)
add_subdirectory(src/embree)
add_subdirectory(src/spline)
add_subdirectory(src/tangent_space)
add_subdirectory(src/deformer)
add_subdirectory(src/armature_picker)
add_subdirectory(src/transfer)
add_subdirectory(src/render)
add_subdirectory(src/io)
add_subdirectory(src/export)
add_subdirectory(src/plugin)
add_subdirectory(src/host)
# The Blender add-on's zip (with libpointanim.so), built with the default target.
add_subdirectory(hosts/blender)
add_subdirectory(tools)

if(PA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(PA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
