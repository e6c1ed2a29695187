# vk/ tests: compiler, device, targets, renderer, golden images.

# ---- vk/compiler.cpp: GLSL -> SPIR-V, includes, file:line errors, cache ----
# SPIRV-Tools (already linked by glslang::SPIRV) validates the output.
add_executable(restyle_vk_compiler_tests compiler_test.cpp)
target_link_libraries(restyle_vk_compiler_tests PRIVATE restyle_vk restyle_warnings SPIRV-Tools GTest::gtest_main)
gtest_discover_tests(restyle_vk_compiler_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")
# ---- end vk/compiler ----
