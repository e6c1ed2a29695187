# Fuzzing the .rsf reader.
#
# rsf_fuzz_replay runs the libFuzzer target over the checked-in corpus with
# any compiler, as the ctest rsf_fuzz_corpus. With RESTYLE_FUZZ=ON (clang)
# rsf_fuzz is the real fuzzer:
#   build-fuzz/bin/rsf_fuzz -max_total_time=300 /tmp/rsf-work tests/fuzz/corpus/rsf
# (new inputs go to the first directory; copy small interesting ones into
# corpus/rsf).

add_executable(rsf_fuzz_replay rsf_fuzz.cpp replay_main.cpp)
target_link_libraries(rsf_fuzz_replay PRIVATE restyle_scene restyle_warnings)
add_test(NAME rsf_fuzz_corpus COMMAND rsf_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/rsf)
set_tests_properties(rsf_fuzz_corpus PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")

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
endif()
