# The SIMD layer (header-only, internal to the build): the instruction sets of the per-set
# kernels, their registers and target attributes (registers.hpp) and the lane-parallel scalar of
# the batched runs (lanes.hpp). Linked as $<BUILD_INTERFACE:auvdx::lanes> by core's batches and
# tuning's exact gradients; not installed, so not part of the package's export sets.
add_library(auvdx_lanes INTERFACE)
add_library(auvdx::lanes ALIAS auvdx_lanes)
target_compile_features(auvdx_lanes INTERFACE cxx_std_20)
target_include_directories(auvdx_lanes INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvdx_lanes INTERFACE Eigen3::Eigen)
