# The installed package seen from outside: install this build into a unique temporary prefix,
# configure and build studies/examples and, with the studies library, studies_in_code/ (the
# studies run from code on the bundled data) against that prefix only, run them and check
# what they print. One test (one script) so that its temporary prefix and build directory are
# its own under `ctest -j`; every step's output is shown on failure.
find_program(AUVDX_CCACHE ccache)
set(AUVDX_PACKAGE_LAUNCHER "")
if(AUVDX_CCACHE)
  set(AUVDX_PACKAGE_LAUNCHER ${AUVDX_CCACHE})
endif()
set(AUVDX_PACKAGE_STUDIES "")
if(TARGET auvdx_studies)
  set(AUVDX_PACKAGE_STUDIES ${CMAKE_CURRENT_SOURCE_DIR}/studies_in_code)
endif()
add_test(NAME package_consumer
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DEXAMPLES_DIR=${PROJECT_SOURCE_DIR}/studies/examples
                 -DSTUDIES_CONSUMER_DIR=${AUVDX_PACKAGE_STUDIES}
                 -DDATA_DIR=${PROJECT_SOURCE_DIR}/data
                 -DCONFIG=$<CONFIG>
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DLAUNCHER=${AUVDX_PACKAGE_LAUNCHER}
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DEXPECT_VERSION=${PROJECT_VERSION}
                 -DTBB_DIR=${TBB_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_package_test.cmake)
set_tests_properties(package_consumer PROPERTIES TIMEOUT 600 LABELS package)
