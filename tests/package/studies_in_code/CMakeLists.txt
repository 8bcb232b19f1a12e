# The studies library used from outside the tree: a project of its own, built by
# run_package_test.cmake against an installed prefix only.
cmake_minimum_required(VERSION 3.22)
project(auvdx_studies_consumer LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(auvdx 0.3 REQUIRED COMPONENTS core tuning studies)

add_executable(studies_in_code studies_in_code.cpp)
target_link_libraries(studies_in_code PRIVATE auvdx::studies)
target_compile_features(studies_in_code PRIVATE cxx_std_20)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(studies_in_code PRIVATE -Wall -Wextra -Werror)
endif()
