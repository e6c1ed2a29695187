# vk/ tests: compiler, device, targets, renderer, golden images.

# ---- vk/compiler.cpp: GLSL -> SPIR-V, includes, file:line errors, cache ----
# SPIRV-Tools (already linked by glslang::SPIRV) validates the output.
add_executable(restyle_vk_compiler_tests compiler_test.cpp)
target_link_libraries(restyle_vk_compiler_tests PRIVATE restyle_vk restyle_warnings SPIRV-Tools GTest::gtest_main)
gtest_discover_tests(restyle_vk_compiler_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")
# ---- end vk/compiler ----

# ---- the renderer: golden images, per-batch state, MSAA, errors ----
add_executable(restyle_render_tests render_test.cpp image_compare.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(restyle_render_tests PRIVATE restyle_vk restyle_warnings GTest::gtest_main)
target_compile_definitions(restyle_render_tests PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           RESTYLE_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(restyle_render_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}" DISCOVERY_TIMEOUT 60)

# ---- steady-state allocations: the render path allocates nothing per frame ----
# Its own binary: it replaces the global operator new / delete to count.
add_executable(restyle_alloc_tests alloc_test.cpp)
target_link_libraries(restyle_alloc_tests PRIVATE restyle_vk restyle_warnings GTest::gtest_main)
target_compile_definitions(restyle_alloc_tests PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(restyle_alloc_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}" DISCOVERY_TIMEOUT 60)

# ---- silhouette methods: smooth silhouettes, image-space edges, their style keys ----
add_executable(restyle_silhouette_methods_tests silhouette_methods_test.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(restyle_silhouette_methods_tests PRIVATE restyle_vk restyle_warnings GTest::gtest_main)
target_compile_definitions(restyle_silhouette_methods_tests PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(restyle_silhouette_methods_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}" DISCOVERY_TIMEOUT 60)
