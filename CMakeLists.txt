cmake_minimum_required(VERSION 3.25)
project(restyle VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(RESTYLE_TESTS "Build the tests" ON)
option(RESTYLE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(RESTYLE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Vulkan REQUIRED)
# Threads before glslang: its targets name Threads::Threads (PLATFORM.md).
find_package(glslang CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)

# Warnings for our own targets only.
add_library(restyle_warnings INTERFACE)
target_compile_options(restyle_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter
                       $<$<COMPILE_LANGUAGE:CXX>:-Wno-missing-field-initializers>)

set(RESTYLE_PRELOAD_PREFIX "")
if(RESTYLE_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # clang links its sanitizer runtime into executables only, so the
    # sanitized librestyle.so would not link (--no-undefined) nor load into
    # an unsanitized program. The fuzz preset sanitizes its fuzzers itself.
    message(FATAL_ERROR "RESTYLE_SANITIZE needs GCC (the asan preset); the fuzz preset's "
                        "fuzzers carry their own sanitizers (an older build-fuzz: remove it, "
                        "or configure it with -DRESTYLE_SANITIZE=OFF)")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # A sanitized layer preloaded into a program needs the ASan runtime
  # loaded before it: restyle and the tests preload it first.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE RESTYLE_ASAN_RUNTIME OUTPUT_STRIP_TRAILING_WHITESPACE)
  add_compile_definitions(RESTYLE_ASAN_RUNTIME="${RESTYLE_ASAN_RUNTIME}")
  set(RESTYLE_PRELOAD_PREFIX "${RESTYLE_ASAN_RUNTIME}:")
endif()

# ccache when installed (development machines; CI builds once from clean).
find_program(RESTYLE_CCACHE ccache)
if(RESTYLE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${RESTYLE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RESTYLE_CCACHE})
endif()

include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(scene)
add_subdirectory(styles)
add_subdirectory(vk)
add_subdirectory(export)
add_subdirectory(intercept)
add_subdirectory(cli)
add_subdirectory(bench)
if(EXISTS ${CMAKE_SOURCE_DIR}/demo/CMakeLists.txt)
  add_subdirectory(demo)
endif()
if(RESTYLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
