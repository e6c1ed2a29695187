# Mesh exports (export/mesh.h): the golden captures and hand-built closed
# meshes written in every format and read back with tinygltf and assimp
# (an independent reader); the glTF checked against the spec's rules.
find_package(TinyGLTF CONFIG REQUIRED)
pkg_check_modules(RESTYLE_ASSIMP REQUIRED IMPORTED_TARGET assimp)
add_executable(restyle_mesh_export_tests
  mesh_export_test.cpp
  mesh_check.cpp
  ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp
)
target_link_libraries(restyle_mesh_export_tests PRIVATE restyle_export_mesh TinyGLTF::TinyGLTF PkgConfig::RESTYLE_ASSIMP
                      nlohmann_json::nlohmann_json restyle_warnings GTest::gtest_main)
target_compile_definitions(restyle_mesh_export_tests PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           RESTYLE_BINARY="$<TARGET_FILE:restyle>")
add_dependencies(restyle_mesh_export_tests restyle)
gtest_discover_tests(restyle_mesh_export_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")

# `restyle ctl capture FILE.glb` on a running OSMesa program (headless).
add_executable(restyle_mesh_live_tests mesh_live_test.cpp mesh_check.cpp)
target_link_libraries(restyle_mesh_live_tests PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json restyle_warnings
                      GTest::gtest_main)
target_compile_definitions(restyle_mesh_live_tests PRIVATE RESTYLE_BINARY="$<TARGET_FILE:restyle>"
                           RESTYLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(restyle_mesh_live_tests restyle restyle_layer app_fork_loop)
gtest_discover_tests(restyle_mesh_live_tests PROPERTIES TIMEOUT 60 ENVIRONMENT "${RESTYLE_TEST_ENV}")

# Vector art (export/vector.h): hidden lines, chaining, SVG / PDF read back by
# xmllint and pdftoppm; glxgears in blueprint against the Vulkan raster image
# (rsvg-convert).
add_executable(restyle_vector_tests vector_test.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(restyle_vector_tests PRIVATE restyle_export restyle_warnings GTest::gtest_main)
target_compile_definitions(restyle_vector_tests PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           RESTYLE_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(restyle_vector_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}")
add_executable(restyle_vector_gears_tests vector_gears_test.cpp)
target_link_libraries(restyle_vector_gears_tests PRIVATE restyle_export restyle_vk restyle_warnings GTest::gtest_main)
target_compile_definitions(restyle_vector_gears_tests PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           RESTYLE_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(restyle_vector_gears_tests PROPERTIES ENVIRONMENT "${RESTYLE_TEST_ENV}" DISCOVERY_TIMEOUT 60)
