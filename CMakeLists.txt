cmake_minimum_required(VERSION 3.22)
project(auvdx VERSION 0.3.0 LANGUAGES CXX)

option(AUVDX_BUILD_CLI "Build the studies library and the auvdx command (needs CLI11, nlohmann-json)" ON)
option(AUVDX_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AUVDX_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# OFF; ON or address: AddressSanitizer + UndefinedBehaviorSanitizer; thread: ThreadSanitizer.
set(AUVDX_SANITIZE OFF CACHE STRING "Sanitizers: OFF, ON (= address), address (ASan + UBSan), thread (TSan)")
set_property(CACHE AUVDX_SANITIZE PROPERTY STRINGS OFF ON address thread)
# The MPI backend of the study engine (studies only; core has no MPI dependency).
set(AUVDX_WITH_MPI AUTO CACHE STRING "MPI backend: AUTO (on when MPI is found), ON (required), OFF")
set_property(CACHE AUVDX_WITH_MPI PROPERTY STRINGS AUTO ON OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

# Warnings and sanitizers are attached per target through this interface library (linked as
# $<BUILD_INTERFACE:auvdx_warnings>, so it is not part of the installed package).
add_library(auvdx_warnings INTERFACE)
target_compile_options(auvdx_warnings INTERFACE -Wall -Wextra -Werror)
string(TOLOWER "${AUVDX_SANITIZE}" AUVDX_SANITIZE_KIND)
if(AUVDX_SANITIZE_KIND MATCHES "^(on|yes|true|1|address)$")
  set(AUVDX_SANITIZE_FLAGS -fsanitize=address -fsanitize=undefined)
  # GCC 12's flow analysis gives false -Wmaybe-uninitialized reports inside libstdc++ under
  # -fsanitize=address (std::function, std::regex); that one warning stays a warning there.
  target_compile_options(auvdx_warnings INTERFACE ${AUVDX_SANITIZE_FLAGS} -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=undefined
                                                  -Wno-error=maybe-uninitialized)
  # Instrumenting the flattened right-hand side (simulate.hpp) of the Jet instantiations takes
  # tens of minutes per file: sanitizer builds leave it unflattened (same arithmetic).
  target_compile_definitions(auvdx_warnings INTERFACE AUVDX_NO_FLATTEN)
elseif(AUVDX_SANITIZE_KIND STREQUAL "thread")
  set(AUVDX_SANITIZE_FLAGS -fsanitize=thread)
  target_compile_options(auvdx_warnings INTERFACE ${AUVDX_SANITIZE_FLAGS} -fno-omit-frame-pointer)
  target_compile_definitions(auvdx_warnings INTERFACE AUVDX_NO_FLATTEN)
  # TSan needs a oneTBB built with -fsanitize=thread (found or built here; see the file).
  include(core/cmake/tsan_tbb.cmake)
elseif(NOT AUVDX_SANITIZE_KIND MATCHES "^(off|no|false|0|)$")
  message(FATAL_ERROR "AUVDX_SANITIZE=${AUVDX_SANITIZE}: allowed values are OFF, ON, address, thread")
endif()
if(AUVDX_SANITIZE_FLAGS)
  target_link_options(auvdx_warnings INTERFACE ${AUVDX_SANITIZE_FLAGS})
endif()

add_subdirectory(core)
if(EXISTS ${PROJECT_SOURCE_DIR}/tuning/CMakeLists.txt)
  add_subdirectory(tuning)
endif()
if(AUVDX_BUILD_CLI)
  add_subdirectory(studies)
endif()

# The installed package: headers, libraries, auvdxConfig.cmake with one export set per
# component (core, tuning), the version file and the auvdx command when it is built.
include(core/cmake/package.cmake)

if(AUVDX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
