# Style loader and texture tests (styles/).
add_executable(restyle_style_tests
  loader_test.cpp
  needs_test.cpp
  textures_test.cpp
  builtin_test.cpp
)
target_link_libraries(restyle_style_tests PRIVATE restyle_styles restyle_warnings GTest::gtest_main)
target_compile_definitions(restyle_style_tests PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(restyle_style_tests TEST_PREFIX "styles." PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")
