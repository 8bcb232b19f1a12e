find_package(TBB REQUIRED)

add_library(auvdx_core
  src/errors.cpp
  src/text.cpp
  src/vehicle.cpp
  src/trajectory.cpp
  src/disturbance.cpp
  src/metrics.cpp
  src/run.cpp
  src/binding.cpp
  src/engine.cpp
  src/loader.cpp
  src/yaml_reader.cpp
  src/controller.cpp
  src/exogenous.cpp
  src/batch.cpp)
add_library(auvdx::core ALIAS auvdx_core)
# Batched runs (batch.hpp) use SSE2 registers (2 doubles) on any x86-64 (the default);
# AUVDX_SIMD=avx2 or avx512 builds everything for that instruction set (4 or 8 doubles per
# register) for CPUs that have it (Eigen needs FMA with AVX-512). -ffp-contract=off: the
# compiler fuses no multiply-add, so the lanes round like the scalar path of the same build.
set(AUVDX_SIMD sse2 CACHE STRING "SIMD instruction set of the build: sse2 (any x86-64), avx2, avx512")
set_property(CACHE AUVDX_SIMD PROPERTY STRINGS sse2 avx2 avx512)
if(AUVDX_SIMD STREQUAL "avx2")
  target_compile_options(auvdx_core PUBLIC -mavx2 -ffp-contract=off)
elseif(AUVDX_SIMD STREQUAL "avx512")
  # GCC 12 reports a false -Wmaybe-uninitialized inside its own avx512fintrin.h
  # (_mm512_extractf64x4_pd, used by Eigen's reductions): kept a warning there.
  target_compile_options(auvdx_core PUBLIC -mavx512f -mfma -ffp-contract=off
                                           -Wno-error=maybe-uninitialized)
elseif(NOT AUVDX_SIMD STREQUAL "sse2")
  message(FATAL_ERROR "AUVDX_SIMD=${AUVDX_SIMD}: allowed values are sse2, avx2, avx512")
endif()
target_compile_features(auvdx_core PUBLIC cxx_std_20)
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/auvdx/version.hpp @ONLY)
target_include_directories(auvdx_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# yaml-cpp and TBB stay private to the code, but a static libauvdx_core.a still needs them at
# link time: CMake exports them as $<LINK_ONLY:...>, and auvdxConfig.cmake finds them.
target_link_libraries(auvdx_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp TBB::tbb $<BUILD_INTERFACE:auvdx_warnings>)
set_target_properties(auvdx_core PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME core)
