# Fuzzing the .rsf reader and the Frame builder.
#
# rsf_fuzz_replay runs the libFuzzer target over the checked-in corpus with
# any compiler, as the ctest rsf_fuzz_corpus. With RESTYLE_FUZZ=ON (clang,
# the fuzz preset) rsf_fuzz is the real fuzzer, under the address and
# undefined-behaviour sanitizers:
#   ./x fuzz 300          # every fuzzer, 300 s each, from its corpus
#   ./x fuzz replay       # every corpus once through its fuzzer (CI)
#   build-fuzz/bin/rsf_fuzz -max_total_time=300 /tmp/rsf-work tests/fuzz/corpus/rsf
# (new inputs go to the first directory; copy small interesting ones into
# corpus/rsf). build_fuzz_replay / build_fuzz do the same for buildFrame()
# (corpus/build), checking every frame with checkFrame() and the unit tests'
# invariant checker (tests/unit/frame_testing.cpp). Each fuzzer X_fuzz is
# built from X_fuzz.cpp and has its corpus in corpus/X (./x finds them so).

add_executable(rsf_fuzz_replay rsf_fuzz.cpp replay_main.cpp)
target_link_libraries(rsf_fuzz_replay PRIVATE restyle_scene restyle_warnings)
add_test(NAME rsf_fuzz_corpus COMMAND rsf_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/rsf)
set_tests_properties(rsf_fuzz_corpus PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")

add_executable(build_fuzz_replay build_fuzz.cpp replay_main.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(build_fuzz_replay PRIVATE restyle_scene restyle_warnings)
add_test(NAME build_fuzz_corpus COMMAND build_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/build)
set_tests_properties(build_fuzz_corpus PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")

if(RESTYLE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RESTYLE_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
  endif()
  # The fuzzers' instrumentation and sanitizers, for their own sources only:
  # the rest of the tree (librestyle.so above all) is built without them,
  # since clang links its sanitizer runtime into executables only.
  add_library(restyle_fuzzer INTERFACE)
  target_compile_options(restyle_fuzzer INTERFACE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(restyle_fuzzer INTERFACE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(restyle_fuzzer INTERFACE restyle_warnings Threads::Threads)

  # The scene sources are compiled into the fuzzer itself (not taken from
  # restyle_scene) so that libFuzzer's coverage instrumentation covers the
  # reader, not only this harness.
  add_executable(rsf_fuzz rsf_fuzz.cpp ${CMAKE_SOURCE_DIR}/scene/stream.cpp ${CMAKE_SOURCE_DIR}/scene/rsf.cpp
    ${CMAKE_SOURCE_DIR}/scene/rsf_textures.cpp ${CMAKE_SOURCE_DIR}/scene/rsf_chunks.cpp ${CMAKE_SOURCE_DIR}/scene/rsf_image.cpp)
  target_link_libraries(rsf_fuzz PRIVATE restyle_fuzzer)

  # The builder fuzzer compiles every source of restyle_scene itself, for the same reason.
  get_target_property(RESTYLE_SCENE_SOURCES restyle_scene SOURCES)
  list(TRANSFORM RESTYLE_SCENE_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/scene/)
  add_executable(build_fuzz build_fuzz.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp ${RESTYLE_SCENE_SOURCES})
  target_link_libraries(build_fuzz PRIVATE restyle_fuzzer)
endif()
