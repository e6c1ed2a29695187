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
