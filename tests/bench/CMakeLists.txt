find_package(benchmark REQUIRED)

# Benchmarks are built with the tests but not run by ctest; run them by hand, e.g.
#   ./build/tests/bench/bench_simulate --benchmark_repetitions=5
# auvdx_add_benchmark(name library src...) links `library` (the least each one needs).
function(auvdx_add_benchmark name library)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${library} benchmark::benchmark auvdx_warnings)
  target_compile_definitions(${name} PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endfunction()

auvdx_add_benchmark(bench_simulate auvdx::core bench_simulate.cpp)
auvdx_add_benchmark(bench_tuning auvdx::tuning bench_tuning.cpp)
if(AUVDX_BUILD_CLI)
  auvdx_add_benchmark(bench_sweep auvdx::studies bench_sweep.cpp)
endif()
auvdx_add_benchmark(bench_batch auvdx::core bench_batch.cpp)
if(AUVDX_BUILD_CLI)
  auvdx_add_benchmark(bench_sensitivity auvdx::studies bench_sensitivity.cpp)
endif()
if(AUVDX_BUILD_CLI)
  auvdx_add_benchmark(bench_montecarlo auvdx::studies bench_montecarlo.cpp)
endif()
if(AUVDX_BUILD_CLI AND AUVDX_HAVE_MPI)
  # The MPI backend (mpirun -np 1/2 of the auvdx command) and the store's commit cost.
  auvdx_add_benchmark(bench_mpi auvdx::studies bench_mpi.cpp)
  target_compile_definitions(bench_mpi PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(bench_mpi auvdx)
endif()
