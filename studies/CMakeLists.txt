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
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The public headers include nlohmann/json.hpp (the store's fingerprints, summaries) and
# CLI/CLI.hpp (the subcommands' registration: commands.hpp, common/flags.hpp,
# common/shared_options.hpp, store.hpp), so both stay public. yaml-cpp, SQLite and MPI are
# private to the code; as for core, the installed static archive exports them as
# $<LINK_ONLY:...> and auvdxConfig.cmake finds them.
target_link_libraries(auvdx_studies
  PUBLIC auvdx::core TBB::tbb nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE yaml-cpp SQLite::SQLite3 $<BUILD_INTERFACE:auvdx_warnings>)
set_target_properties(auvdx_studies PROPERTIES EXPORT_NAME studies)
if(TARGET auvdx::tuning)
  target_link_libraries(auvdx_studies PUBLIC auvdx::tuning)
endif()

# The MPI backend (mpi.hpp): AUVDX_WITH_MPI = AUTO | ON | OFF (top-level CMakeLists.txt).
string(TOUPPER "${AUVDX_WITH_MPI}" AUVDX_WITH_MPI_KIND)
if(NOT AUVDX_WITH_MPI_KIND MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "AUVDX_WITH_MPI=${AUVDX_WITH_MPI}: allowed values are AUTO, ON, OFF")
endif()
set(AUVDX_HAVE_MPI OFF)
if(AUVDX_WITH_MPI_KIND STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(AUVDX_HAVE_MPI ON)
elseif(AUVDX_WITH_MPI_KIND STREQUAL "AUTO")
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(AUVDX_HAVE_MPI ON)
  endif()
endif()
if(AUVDX_HAVE_MPI)
  target_link_libraries(auvdx_studies PRIVATE MPI::MPI_CXX)
  target_compile_definitions(auvdx_studies PRIVATE AUVDX_HAVE_MPI=1 OMPI_SKIP_MPICXX=1)
else()
  target_compile_definitions(auvdx_studies PRIVATE AUVDX_HAVE_MPI=0)
endif()
set(AUVDX_HAVE_MPI ${AUVDX_HAVE_MPI} PARENT_SCOPE)
message(STATUS "auvdx: MPI backend ${AUVDX_HAVE_MPI} (AUVDX_WITH_MPI=${AUVDX_WITH_MPI})")

add_executable(auvdx src/main.cpp)
target_link_libraries(auvdx PRIVATE auvdx::studies auvdx_warnings)
target_compile_definitions(auvdx PRIVATE AUVDX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
