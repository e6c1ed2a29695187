# Benchmarks (./x bench runs bench/run.sh, which runs these). meshoptimizer
# (Debian's libmeshoptimizer-dev) is the reference reconstruct.cpp measures
# against; it is used here only.
find_package(meshoptimizer CONFIG)
if(meshoptimizer_FOUND)
  add_executable(restyle_bench_reconstruct reconstruct.cpp)
  target_link_libraries(restyle_bench_reconstruct PRIVATE restyle_scene meshoptimizer::meshoptimizer restyle_warnings)
else()
  message(WARNING "meshoptimizer not found (libmeshoptimizer-dev): restyle_bench_reconstruct is not built")
endif()

# Rendering with every built-in style (issue 4): time per frame of
# Restyler::render and the passthrough error against the demo's own image.
add_executable(restyle_bench_render render.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp
               ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp)
target_link_libraries(restyle_bench_render PRIVATE restyle_vk restyle_warnings)
target_compile_definitions(restyle_bench_render PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Welding tolerance against the truth (issue 6): false merges and false
# splits on soups of known topology with perturbed copies, against time.
add_executable(restyle_bench_weld weld.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(restyle_bench_weld PRIVATE restyle_scene restyle_warnings)

# Numerical stability end to end (issue 6): the stiff cases of the scene
# tests drawn by Restyler::render against tame references. Also a ctest
# test (tests/CMakeLists.txt: restyle_stability).
add_executable(restyle_bench_stability stability.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp
               ${CMAKE_SOURCE_DIR}/tests/vk/image_compare.cpp)
target_link_libraries(restyle_bench_stability PRIVATE restyle_vk restyle_warnings)

# What is left out (issue 6): each built-in style's scene steps and their
# build time against needs = all.
add_executable(restyle_bench_needs needs.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(restyle_bench_needs PRIVATE restyle_scene restyle_styles restyle_warnings)
target_compile_definitions(restyle_bench_needs PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Silhouette methods (issue 6, benchmark 3): error against the true
# silhouette of analytic shapes, against time per frame; plots by gnuplot.
add_executable(restyle_bench_silhouette silhouette.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(restyle_bench_silhouette PRIVATE restyle_vk restyle_warnings)
target_compile_definitions(restyle_bench_silhouette PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Vector art against gl2ps (issue 7): file size, time and line segments of
# restyle export's SVG/PDF and gl2ps's (GL feedback in an OSMesa context).
# OSMesa is linked before gl2ps so that gl2ps's GL calls bind to OSMesa's
# GL, not to the GLVND libGL it was linked with (no GLX context here).
find_library(RESTYLE_GL2PS gl2ps)
if(RESTYLE_GL2PS)
  add_executable(restyle_bench_vector vector_vs_gl2ps.cpp)
  target_link_libraries(restyle_bench_vector PRIVATE restyle_export PkgConfig::OSMESA ${RESTYLE_GL2PS} restyle_warnings)
  target_compile_definitions(restyle_bench_vector PRIVATE RESTYLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
else()
  message(WARNING "gl2ps not found (libgl2ps-dev): restyle_bench_vector is not built")
endif()

# Eye space from clip positions with an assumed field of view (issue 13):
# crease, silhouette and normal error against the error of the assumption.
add_executable(restyle_bench_fov fov.cpp ${CMAKE_SOURCE_DIR}/tests/unit/frame_testing.cpp)
target_link_libraries(restyle_bench_fov PRIVATE restyle_mirror restyle_scene restyle_warnings)
target_include_directories(restyle_bench_fov PRIVATE ${CMAKE_SOURCE_DIR})

# Capture after the vertex stage (issue 13): a GLSL program of 100k and 1M
# vertices (OSMesa) natively, under the layer passing through, and recording
# (every draw captured), side by side in one run.
add_executable(restyle_bench_capture capture.cpp)
target_link_libraries(restyle_bench_capture PRIVATE PkgConfig::OSMESA restyle_warnings)
target_include_directories(restyle_bench_capture PRIVATE ${CMAKE_SOURCE_DIR})
