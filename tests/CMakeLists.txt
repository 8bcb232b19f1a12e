find_package(GTest REQUIRED)
include(GoogleTest)

# One helper for every suite: links the aliases the way an outside user would.
function(auvdx_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE auvdx::studies GTest::gtest_main auvdx_warnings)
  target_compile_definitions(${name} PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

if(AUVDX_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Core suites (issue 2).
