# The hostile probe of the whole command surface (probe.py, cases.py): bad input, hostile
# study directories (edited summaries and tables, planted journals and manifests, foreign or
# edited stores, recorded commands), file-size limits and mpirun, each case classified as a
# user would see it. It fails when any case is silently wrong, leaves a set mixed or lost,
# ends uncaught, or refuses with a message that does not name what the user gave.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 COMPONENTS Interpreter REQUIRED)
add_test(NAME probe_command_surface
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/probe.py $<TARGET_FILE:auvdx>
                 ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(probe_command_surface PROPERTIES TIMEOUT 900)
