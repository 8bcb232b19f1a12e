find_package(GTest REQUIRED)
include(GoogleTest)

# One helper for every suite: links the aliases the way an outside user would.
# auvdx_add_test(name src...) links auvdx::studies (and through it core and tuning); it needs
#   AUVDX_BUILD_CLI (callers test `if(AUVDX_BUILD_CLI)` or sit in a directory added only then);
# auvdx_add_tuning_test(name src...) links auvdx::tuning (and core);
# auvdx_add_core_test(name src...) links auvdx::core only.
function(auvdx_add_suite name library)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest_main auvdx_warnings)
  target_compile_definitions(${name} PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
function(auvdx_add_test name)
  if(NOT AUVDX_BUILD_CLI)
    message(FATAL_ERROR "auvdx_add_test(${name}) links auvdx::studies, which is not built with AUVDX_BUILD_CLI=OFF")
  endif()
  auvdx_add_suite(${name} auvdx::studies ${ARGN})
endfunction()
function(auvdx_add_tuning_test name)
  auvdx_add_suite(${name} auvdx::tuning ${ARGN})
endfunction()
function(auvdx_add_core_test name)
  auvdx_add_suite(${name} auvdx::core ${ARGN})
endfunction()

if(AUVDX_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Core suites.
auvdx_add_core_test(test_core_physics test_core_physics.cpp)
auvdx_add_core_test(test_core_dynamics test_core_dynamics.cpp)
auvdx_add_core_test(test_control_law test_control_law.cpp)
auvdx_add_core_test(test_run_model test_run_model.cpp)
find_package(Ceres REQUIRED)
auvdx_add_core_test(test_core_jet test_core_jet.cpp)
target_link_libraries(test_core_jet PRIVATE Ceres::ceres)
auvdx_add_core_test(test_core_inputs test_core_inputs.cpp)
auvdx_add_core_test(test_core_alloc test_core_alloc.cpp)
auvdx_add_core_test(test_engine test_engine.cpp)
auvdx_add_core_test(test_requirement test_requirement.cpp)
auvdx_add_tuning_test(test_uncertainty test_uncertainty.cpp)
auvdx_add_tuning_test(test_estimators test_estimators.cpp)
auvdx_add_tuning_test(test_local_sensitivity test_local_sensitivity.cpp)
auvdx_add_tuning_test(test_gradient test_gradient.cpp)
# The derivative scalar of each path is chosen through tuning's private gradient.hpp.
target_include_directories(test_gradient PRIVATE ${PROJECT_SOURCE_DIR}/tuning/src)

# The umbrella header names every public header of core and tuning.
add_test(NAME umbrella_header_complete
         COMMAND ${CMAKE_COMMAND} -DUMBRELLA=${PROJECT_SOURCE_DIR}/core/include/auvdx/auvdx.hpp
                 -DINCLUDE_ROOTS=${PROJECT_SOURCE_DIR}/core/include$<SEMICOLON>${PROJECT_SOURCE_DIR}/tuning/include
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_umbrella.cmake)

# The library runs on any x86-64: AVX instructions only in the batch kernels that run_batch
# dispatches to at run time (batch.hpp); in optimised builds those use ymm/zmm registers.
add_test(NAME isa_confinement
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/isa_confinement.sh ${CMAKE_OBJDUMP}
                 $<TARGET_FILE:auvdx_core> $<IF:$<BOOL:${AUVDX_SANITIZE}>,narrow,wide>)
# The same for tuning: AVX only in the exact gradients' kernels (tuning/src/gradient_kernels.cpp).
add_test(NAME isa_confinement_tuning
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/isa_confinement.sh ${CMAKE_OBJDUMP}
                 $<TARGET_FILE:auvdx_tuning> $<IF:$<BOOL:${AUVDX_SANITIZE}>,narrow,wide>)

# The installed package, used from outside the tree (studies/examples and
# package/studies_in_code).
add_subdirectory(package)

# Suites that drive the auvdx command or link the studies library: only with the CLI.
if(AUVDX_BUILD_CLI)
  find_package(nlohmann_json 3 REQUIRED)
  auvdx_add_core_test(test_cli_simulate test_cli_simulate.cpp)
  target_link_libraries(test_cli_simulate PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli_simulate PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_cli_simulate auvdx)
  auvdx_add_test(test_tuning test_tuning.cpp)
  auvdx_add_test(test_tune_cli test_tune_cli.cpp)
  auvdx_add_test(test_tune_robust test_tune_robust.cpp)
  auvdx_add_test(test_reproduce test_reproduce.cpp)
  target_compile_definitions(test_reproduce PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_reproduce auvdx)
  auvdx_add_test(test_run_result_codec test_run_result_codec.cpp)
  auvdx_add_test(test_reproduce_cli test_reproduce_cli.cpp)
  target_compile_definitions(test_reproduce_cli PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_reproduce_cli auvdx)
  find_package(SQLite3 REQUIRED)
  auvdx_add_test(test_sweep test_sweep.cpp)
  auvdx_add_test(test_sweep_guards test_sweep_guards.cpp)
  target_link_libraries(test_sweep PRIVATE SQLite::SQLite3)
  target_link_libraries(test_sweep_guards PRIVATE SQLite::SQLite3)
  auvdx_add_test(test_output_set test_output_set.cpp)
  target_compile_definitions(test_output_set PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_output_set auvdx)
  auvdx_add_test(test_store test_store.cpp)
  target_link_libraries(test_store PRIVATE SQLite::SQLite3)
  auvdx_add_test(test_study_shape test_study_shape.cpp)
  target_link_libraries(test_study_shape PRIVATE SQLite::SQLite3)
  target_compile_definitions(test_study_shape PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_study_shape auvdx)
  auvdx_add_test(test_store_trust test_store_trust.cpp)
  target_link_libraries(test_store_trust PRIVATE SQLite::SQLite3)
  target_compile_definitions(test_store_trust PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_store_trust auvdx)
  auvdx_add_test(test_tune_resume test_tune_resume.cpp)
  target_link_libraries(test_tune_resume PRIVATE SQLite::SQLite3)
  # The MPI backend and shards through the command (mpirun from openmpi-bin; .ci/setup).
  if(AUVDX_HAVE_MPI)
    auvdx_add_core_test(test_mpi test_mpi.cpp)
    target_link_libraries(test_mpi PRIVATE SQLite::SQLite3)
    target_compile_definitions(test_mpi PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>"
                               AUVDX_LSAN_MPI_SUPP="${CMAKE_CURRENT_SOURCE_DIR}/lsan-mpi.supp")
    add_dependencies(test_mpi auvdx)
  endif()
  # Sizes bounded, messages that name what was typed, --set, --require and the envelope's
  # intervals, through the auvdx command.
  foreach(suite test_cli_bounds test_cli_messages test_cli_set test_cli_require
          test_sweep_intervals)
    auvdx_add_core_test(${suite} ${suite}.cpp)
    target_compile_definitions(${suite} PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
    add_dependencies(${suite} auvdx)
  endforeach()
  target_link_libraries(test_cli_require PRIVATE nlohmann_json::nlohmann_json)
  target_link_libraries(test_sweep_intervals PRIVATE nlohmann_json::nlohmann_json)
  # Commands that do not distribute, under mpirun (skipped without mpirun).
  if(AUVDX_HAVE_MPI)
    auvdx_add_core_test(test_mpi_commands test_mpi_commands.cpp)
    target_compile_definitions(test_mpi_commands PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
    add_dependencies(test_mpi_commands auvdx)
  endif()
  target_link_libraries(test_output_set PRIVATE nlohmann_json::nlohmann_json)
  auvdx_add_test(test_sensitivity test_sensitivity.cpp)
  target_link_libraries(test_sensitivity PRIVATE SQLite::SQLite3)
  # Text from a study directory never runs as gnuplot code; figure failures fail the command.
  auvdx_add_test(test_gnuplot_safety test_gnuplot_safety.cpp)
  target_compile_definitions(test_gnuplot_safety PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_gnuplot_safety auvdx)

  # Sub-directories owned by other suites (fuzzing of the loaders, reports in a browser);
  # they may use auvdx_add_test, auvdx_add_tuning_test and auvdx_add_core_test.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
    add_subdirectory(fuzz)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/browser/CMakeLists.txt)
    add_subdirectory(browser)
  endif()
endif()
auvdx_add_core_test(test_nominal_errors test_nominal_errors.cpp)
auvdx_add_tuning_test(test_robust_tuning test_robust_tuning.cpp)
auvdx_add_core_test(test_batch test_batch.cpp)

# Monte Carlo robustness: the library and the `auvdx montecarlo` command.
if(AUVDX_BUILD_CLI)
  auvdx_add_test(test_montecarlo test_montecarlo.cpp)
  target_link_libraries(test_montecarlo PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_montecarlo PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
  add_dependencies(test_montecarlo auvdx)
endif()

# The command-surface probe (tests/probe): every subcommand against hostile input.
if(AUVDX_BUILD_CLI)
  add_subdirectory(probe)
endif()
