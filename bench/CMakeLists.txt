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
