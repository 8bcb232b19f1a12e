find_package(benchmark REQUIRED)

# Benchmarks are built with the tests but not run by ctest; run them by hand, e.g.
#   ./build/tests/bench/bench_simulate --benchmark_repetitions=5
function(auvdx_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE auvdx::studies benchmark::benchmark auvdx_warnings)
  target_compile_definitions(${name} PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endfunction()

auvdx_add_benchmark(bench_simulate bench_simulate.cpp)
auvdx_add_benchmark(bench_sweep bench_sweep.cpp)
auvdx_add_benchmark(bench_tuning bench_tuning.cpp)
