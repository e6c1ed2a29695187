# A fake libGL.so.1 that records calls, and the dispatch tests run against it
# under the layer.
add_library(fakegl SHARED fakegl.c)
set_target_properties(fakegl PROPERTIES OUTPUT_NAME GL SOVERSION 1
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fakegl
                      C_VISIBILITY_PRESET hidden)
# Like a real driver, the fake binds its own functions internally.
target_link_options(fakegl PRIVATE -Wl,-Bsymbolic)

add_executable(restyle_dispatch_tests dispatch_test.cpp)
target_link_libraries(restyle_dispatch_tests PRIVATE restyle_scene restyle_warnings GTest::gtest ${CMAKE_DL_LIBS})
target_sources(restyle_dispatch_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_dependencies(restyle_dispatch_tests fakegl restyle_layer)
set(env "${RESTYLE_TEST_ENV};LD_PRELOAD=${RESTYLE_PRELOAD_PREFIX}${CMAKE_BINARY_DIR}/lib/librestyle.so;LD_LIBRARY_PATH=${CMAKE_BINARY_DIR}/fakegl;ASAN_OPTIONS=detect_leaks=0")
# (add_test, not gtest_discover_tests: its PROPERTIES split an environment list.)
add_test(NAME Dispatch.LookupsAndForwarding COMMAND restyle_dispatch_tests --gtest_filter=-*Capture*)
set_tests_properties(Dispatch.LookupsAndForwarding PROPERTIES ENVIRONMENT "${env}")
# The capture test alone gets a capture path (other tests would write empty captures there at exit).
set(capture ${CMAKE_BINARY_DIR}/test-runtime/fakegl.rsf)
add_test(NAME Dispatch.CapturesThroughTheFake COMMAND restyle_dispatch_tests --gtest_filter=Dispatch.CapturesThroughTheFake)
set_tests_properties(Dispatch.CapturesThroughTheFake PROPERTIES ENVIRONMENT
  "${env};RESTYLE_CAPTURE=${capture};RESTYLE_FRAMES=1;FAKEGL_CAPTURE_PATH=${capture}")
