find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)  # the results store (store.hpp)

# The studies library: every source under src/ (one folder per study); main.cpp is the CLI
# entry point.
file(GLOB_RECURSE AUVDX_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM AUVDX_STUDY_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
add_library(auvdx_studies ${AUVDX_STUDY_SOURCES})
add_library(auvdx::studies ALIAS auvdx_studies)
target_compile_features(auvdx_studies PUBLIC cxx_std_20)
target_include_directories(auvdx_studies PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(auvdx_studies
  PUBLIC auvdx::core TBB::tbb nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE yaml-cpp SQLite::SQLite3 auvdx_warnings)
if(TARGET auvdx::tuning)
  target_link_libraries(auvdx_studies PUBLIC auvdx::tuning)
endif()

add_executable(auvdx src/main.cpp)
target_link_libraries(auvdx PRIVATE auvdx::studies auvdx_warnings)
target_compile_definitions(auvdx PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
