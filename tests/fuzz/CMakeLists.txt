# Fuzzing the .rsf reader and the Frame builder.
#
# rsf_fuzz_replay runs the libFuzzer target over the checked-in corpus with
# any compiler, as the ctest rsf_fuzz_corpus. With RESTYLE_FUZZ=ON (clang)
# rsf_fuzz is the real fuzzer:
#   build-fuzz/bin/rsf_fuzz -max_total_time=300 /tmp/rsf-work tests/fuzz/corpus/rsf
# (new inputs go to the first directory; copy small interesting ones into
# corpus/rsf). build_fuzz_replay / build_fuzz do the same for buildFrame()
# (corpus/build), checking every frame with checkFrame() and the unit tests'
# invariant checker (tests/unit/frame_testing.cpp).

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
  # The scene sources are compiled into the fuzzer itself (not taken from
  # restyle_scene) so that libFuzzer's coverage instrumentation covers the
  # reader, not only this harness.
  add_executable(rsf_fuzz rsf_fuzz.cpp ${CMAKE_SOURCE_DIR}/scene/stream.cpp ${CMAKE_SOURCE_DIR}/scene/rsf.cpp)
  target_compile_options(rsf_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(rsf_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(rsf_fuzz PRIVATE restyle_warnings)

  # The builder fuzzer compiles every source of restyle_scene itself, for the same reason.
  get_target_property(RESTYLE_SCENE_SOURCES restyle_scene SOURCES)
  list(TRANSFORM RESTYLE_SCENE_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/scene/)
  add_executable(build_fuzz build_fuzz.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp ${RESTYLE_SCENE_SOURCES})
  target_compile_options(build_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(build_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(build_fuzz PRIVATE restyle_warnings)
endif()
