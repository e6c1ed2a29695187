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
add_subdirectory(styles)
add_subdirectory(vk)
add_subdirectory(export)

add_test(NAME layer_exports COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh
         ${CMAKE_BINARY_DIR}/lib/librestyle.so ${CMAKE_BINARY_DIR}/intercept/entrypoints.inc)

# The GPU layout header shared with GLSL compiles as GLSL.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
add_test(NAME glsl_frame_layout
         COMMAND ${GLSLANG_VALIDATOR} -V -I${CMAKE_SOURCE_DIR}/shaders -o ${CMAKE_BINARY_DIR}/frame_layout.spv
                 ${CMAKE_CURRENT_SOURCE_DIR}/glsl/frame_layout.comp)

# Numerical stability end to end (bench/stability.cpp): the stiff cases
# drawn with passthrough, toon and pencil against tame references, the
# validation layer on.
add_test(NAME restyle_stability COMMAND restyle_bench_stability --validate)
set_tests_properties(restyle_stability PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}" TIMEOUT 120)
