find_package(TBB REQUIRED)

add_subdirectory(lanes)

add_library(auvdx_core
  src/errors.cpp
  src/text.cpp
  src/vehicle.cpp
  src/trajectory.cpp
  src/disturbance.cpp
  src/metrics.cpp
  src/requirement.cpp
  src/run.cpp
  src/binding.cpp
  src/engine.cpp
  src/loader.cpp
  src/yaml_reader.cpp
  src/controller.cpp
  src/exogenous.cpp
  src/batch.cpp)
add_library(auvdx::core ALIAS auvdx_core)
# Batched runs (batch.hpp): batch.cpp compiles the batched simulation for SSE2, AVX2 and
# AVX-512 (functions with a target attribute, the lane types of auvdx::lanes) and picks one at
# run time. -ffp-contract=off: nothing is fused into a multiply-add, so every lane rounds like
# the scalar path; -fno-math-errno: √ of a register is one instruction (errno is never read
# here).
set_source_files_properties(src/batch.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
target_compile_features(auvdx_core PUBLIC cxx_std_20)
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/auvdx/version.hpp @ONLY)
target_include_directories(auvdx_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# yaml-cpp and TBB stay private to the code, but a static libauvdx_core.a still needs them at
# link time: CMake exports them as $<LINK_ONLY:...>, and auvdxConfig.cmake finds them. The
# SIMD layer is headers only, used inside the build: $<BUILD_INTERFACE:...> keeps it out of
# the exported link interface.
target_link_libraries(auvdx_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp TBB::tbb $<BUILD_INTERFACE:auvdx::lanes> $<BUILD_INTERFACE:auvdx_warnings>)
set_target_properties(auvdx_core PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME core)
