find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
# Header-only Boost (Sobol sequences, Student t and erf) inside the sources only: not needed
# by a consumer of the installed library.
find_package(Boost 1.74 REQUIRED)

add_library(auvdx_tuning
  src/space.cpp
  src/cost.cpp
  src/tuner.cpp
  src/ceres.cpp
  src/uncertainty.cpp
  src/sampling.cpp
  src/estimators.cpp
  src/local.cpp
  src/gradient_kernels.cpp)
add_library(auvdx::tuning ALIAS auvdx_tuning)
target_compile_features(auvdx_tuning PUBLIC cxx_std_20)
target_include_directories(auvdx_tuning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Ceres (and its Eigen/glog headers) are private to the library and included as SYSTEM. As for
# core, the private libraries are exported as $<LINK_ONLY:...> for the static archive.
target_link_libraries(auvdx_tuning
  PUBLIC auvdx::core
  PRIVATE NLopt::nlopt Ceres::ceres TBB::tbb yaml-cpp $<BUILD_INTERFACE:Boost::headers>
          $<BUILD_INTERFACE:auvdx::lanes> $<BUILD_INTERFACE:auvdx_warnings>)
set_target_properties(auvdx_tuning PROPERTIES EXPORT_NAME tuning)
# The exact gradients' kernels (gradient_kernels.cpp, vdual.hpp) are compiled for SSE2, AVX2 and
# AVX-512 (functions with a target attribute, picked at run time) with the register types and
# target attributes of auvdx::lanes (auvdx/lanes/registers.hpp, the one definition of both that
# core's batches use too). -ffp-contract=off: nothing is fused into a multiply-add, so a value
# part rounds like the double run on every instruction set; -fno-math-errno as for core's
# batches.
set_source_files_properties(src/gradient_kernels.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
