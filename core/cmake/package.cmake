# Install rules of the auvdx package (included from the top-level CMakeLists.txt).
#
# Layout under the prefix:
#   include/auvdx/auvdx.hpp            umbrella header (core and tuning)
#   include/auvdx/version.hpp          generated from the project version
#   include/auvdx/core/*.hpp           component core
#   include/auvdx/tuning/*.hpp         component tuning
#   include/auvdx/studies/**/*.hpp     component studies (when AUVDX_BUILD_CLI is ON)
#   lib/libauvdx_core.a, lib/libauvdx_tuning.a, lib/libauvdx_studies.a
#   lib/cmake/auvdx/auvdxConfig.cmake, auvdxConfigVersion.cmake,
#   lib/cmake/auvdx/auvdx-<component>-targets*.cmake (one export set per component)
#   bin/auvdx                          when AUVDX_BUILD_CLI is ON
include(CMakePackageConfigHelpers)

set(AUVDX_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/auvdx)
set(AUVDX_INSTALLED_COMPONENTS "")

# One component: the headers of <folder>/include, the library auvdx_<component> and its export
# set auvdx-<component>-targets.
function(auvdx_install_component component)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${component}/include/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
  install(TARGETS auvdx_${component} EXPORT auvdx-${component}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT auvdx-${component}-targets NAMESPACE auvdx::
          DESTINATION ${AUVDX_INSTALL_CMAKEDIR})
  set(AUVDX_INSTALLED_COMPONENTS ${AUVDX_INSTALLED_COMPONENTS} ${component} PARENT_SCOPE)
endfunction()

auvdx_install_component(core)
install(FILES ${PROJECT_BINARY_DIR}/generated/auvdx/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/auvdx)

if(TARGET auvdx_tuning)
  auvdx_install_component(tuning)
endif()

# The studies (sweep, Monte Carlo, sensitivity, tune, reproduce, the results store) as a
# library. Whether it was built with tuning and with the MPI backend is recorded here: the
# config file then loads tuning with it and finds MPI, which the static archive links.
set(AUVDX_STUDIES_WITH_TUNING OFF)
set(AUVDX_STUDIES_WITH_MPI OFF)
if(TARGET auvdx_studies)
  auvdx_install_component(studies)
  if(TARGET auvdx_tuning)
    set(AUVDX_STUDIES_WITH_TUNING ON)
  endif()
  if(AUVDX_HAVE_MPI)
    set(AUVDX_STUDIES_WITH_MPI ON)
  endif()
endif()

if(TARGET auvdx)
  install(TARGETS auvdx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # The bundled data, found by an installed auvdx at ../share/auvdx beside its bin directory.
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/auvdx)
endif()

# A sanitized static library cannot be linked without its sanitizer runtime: an installed
# sanitized build passes the sanitizer link flags on to its consumers.
if(AUVDX_SANITIZE_FLAGS)
  target_link_options(auvdx_core INTERFACE "$<INSTALL_INTERFACE:${AUVDX_SANITIZE_FLAGS}>")
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/core/cmake/auvdxConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/package/auvdxConfig.cmake
                              INSTALL_DESTINATION ${AUVDX_INSTALL_CMAKEDIR})
# 0.3.x satisfies find_package(auvdx 0.3); 0.2 and 0.4 do not (the API is not stable yet).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/auvdxConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/auvdxConfig.cmake
              ${PROJECT_BINARY_DIR}/package/auvdxConfigVersion.cmake
        DESTINATION ${AUVDX_INSTALL_CMAKEDIR})
