# Examples of auvdx used as an installed C++ package. A project of its own: build it against
# an installed prefix, e.g.
#   cmake --install build --prefix /opt/auvdx
#   cmake -S studies/examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/auvdx
#   cmake --build build-examples && build-examples/simulate_in_code && build-examples/tune_in_code
cmake_minimum_required(VERSION 3.22)
project(auvdx_examples LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(auvdx 0.3 REQUIRED COMPONENTS core tuning)

# (a) A vehicle, a controller and a scenario built in code (no files), simulated.
add_executable(simulate_in_code simulate_in_code.cpp)
target_link_libraries(simulate_in_code PRIVATE auvdx::core)

# (b) Gains tuned from code.
add_executable(tune_in_code tune_in_code.cpp)
target_link_libraries(tune_in_code PRIVATE auvdx::core auvdx::tuning)

foreach(example simulate_in_code tune_in_code)
  target_compile_features(${example} PRIVATE cxx_std_20)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${example} PRIVATE -Wall -Wextra -Werror)
  endif()
endforeach()
