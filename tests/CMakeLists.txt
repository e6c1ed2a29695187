find_package(GTest REQUIRED)
include(GoogleTest)

# Environment every test runs in: no window system unless a test starts Xvfb,
# and a private runtime directory.
set(RESTYLE_TEST_ENV "XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/test-runtime")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-runtime)

add_subdirectory(unit)
add_subdirectory(apps)
add_subdirectory(e2e)
add_subdirectory(fuzz)
add_subdirectory(fakegl)

add_test(NAME layer_exports COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh
         ${CMAKE_BINARY_DIR}/lib/librestyle.so ${CMAKE_BINARY_DIR}/intercept/entrypoints.inc)
