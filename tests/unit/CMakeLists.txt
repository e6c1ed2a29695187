add_executable(restyle_unit_tests
  rsf_test.cpp
  rsf_image_test.cpp
  image_error_test.cpp
  stream_test.cpp
  gpu_test.cpp
)
target_link_libraries(restyle_unit_tests PRIVATE restyle_scene restyle_warnings GTest::gtest_main)
gtest_discover_tests(restyle_unit_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")

# The state mirror, fed by hand, with a fake sink in place of the layer.
add_executable(restyle_mirror_tests mirror_test.cpp camera_test.cpp fake_sink.cpp)
target_link_libraries(restyle_mirror_tests PRIVATE restyle_mirror restyle_warnings GTest::gtest_main)
gtest_discover_tests(restyle_mirror_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")

# The Frame builder (scene/build.cpp): hand-built meshes, properties against a
# brute-force reference, and the numerical-stability cases of issue 3.
add_executable(restyle_frame_tests
  frame_test.cpp
  frame_properties_test.cpp
  frame_stability_test.cpp
  frame_testing.cpp
)
target_link_libraries(restyle_frame_tests PRIVATE restyle_scene restyle_warnings GTest::gtest_main)
gtest_discover_tests(restyle_frame_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")
