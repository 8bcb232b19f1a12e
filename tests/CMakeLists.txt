find_package(GTest REQUIRED)
include(GoogleTest)

# One helper for every suite: links the aliases the way an outside user would.
# auvdx_add_test(name src...) links auvdx::studies (and through it core and tuning);
# auvdx_add_core_test(name src...) links auvdx::core only.
function(auvdx_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE auvdx::studies GTest::gtest_main auvdx_warnings)
  target_compile_definitions(${name} PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
function(auvdx_add_core_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE auvdx::core GTest::gtest_main auvdx_warnings)
  target_compile_definitions(${name} PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

if(AUVDX_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Core suites (issue 2).
auvdx_add_core_test(test_core_physics test_core_physics.cpp)
auvdx_add_core_test(test_core_dynamics test_core_dynamics.cpp)
find_package(Ceres REQUIRED)
auvdx_add_core_test(test_core_jet test_core_jet.cpp)
target_link_libraries(test_core_jet PRIVATE Ceres::ceres)
auvdx_add_core_test(test_core_inputs test_core_inputs.cpp)
find_package(nlohmann_json 3 REQUIRED)
auvdx_add_core_test(test_cli_simulate test_cli_simulate.cpp)
target_link_libraries(test_cli_simulate PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_simulate PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
add_dependencies(test_cli_simulate auvdx)
auvdx_add_test(test_tuning test_tuning.cpp)
auvdx_add_test(test_reproduce test_reproduce.cpp)
target_compile_definitions(test_reproduce PRIVATE AUVDX_BIN="$<TARGET_FILE:auvdx>")
add_dependencies(test_reproduce auvdx)
