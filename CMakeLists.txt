cmake_minimum_required(VERSION 3.22)
project(auvdx VERSION 0.2.0 LANGUAGES CXX)

option(AUVDX_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AUVDX_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(AUVDX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

# Warnings and sanitizers are attached per target through this interface library.
add_library(auvdx_warnings INTERFACE)
target_compile_options(auvdx_warnings INTERFACE -Wall -Wextra -Werror)
if(AUVDX_SANITIZE)
  # GCC 12's flow analysis gives false -Wmaybe-uninitialized reports inside libstdc++ under
  # -fsanitize=address (std::function, std::regex); that one warning stays a warning there.
  target_compile_options(auvdx_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=undefined
                                                  -Wno-error=maybe-uninitialized)
  target_link_options(auvdx_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(core)
if(EXISTS ${PROJECT_SOURCE_DIR}/tuning/CMakeLists.txt)
  add_subdirectory(tuning)
endif()
add_subdirectory(studies)

if(AUVDX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
