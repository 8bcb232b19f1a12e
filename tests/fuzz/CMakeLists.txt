# Fuzzing of every input loader: one libFuzzer target per loader, and with any
# compiler one corpus-replay test per target (fuzz_replay_<target>) that runs the same
# LLVMFuzzerTestOneInput over the seed corpus (corpus/<target>/) and every saved finding
# (findings/<target>/), so a finding, once fixed, stays fixed.
#
# libFuzzer targets (fuzz_<target>) are built only with -DAUVDX_FUZZ=ON and clang, the whole
# build then compiled with -fsanitize=fuzzer-no-link,address,undefined (tests/fuzz/run.sh
# configures such a build, builds the targets and runs them).
#
# Included from tests/CMakeLists.txt (add_subdirectory(fuzz)); also the home of
# test_yaml_reader, the suite of the strict YAML reader.
option(AUVDX_FUZZ "Build the libFuzzer targets tests/fuzz/fuzz_* (clang only)" OFF)
if(AUVDX_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "AUVDX_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(AUVDX_FUZZ)
  # A fuzz build looks for crashes, not lint: clang's warnings (which g++ does not give) are
  # shown but do not stop it. The normal g++ build keeps -Werror.
  get_target_property(auvdx_fuzz_warning_opts auvdx_warnings INTERFACE_COMPILE_OPTIONS)
  list(REMOVE_ITEM auvdx_fuzz_warning_opts -Werror)
  set_target_properties(auvdx_warnings PROPERTIES INTERFACE_COMPILE_OPTIONS "${auvdx_fuzz_warning_opts}")
endif()

find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(AUVDX_FUZZ_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../data ABSOLUTE)

# The suite of the YAML reader (duplicate, complex and non-UTF-8 keys and strings).
add_executable(test_yaml_reader test_yaml_reader.cpp)
target_link_libraries(test_yaml_reader PRIVATE auvdx::core GTest::gtest_main auvdx_warnings)
target_compile_definitions(test_yaml_reader PRIVATE AUVDX_DATA_DIR="${AUVDX_FUZZ_DATA_DIR}")
gtest_discover_tests(test_yaml_reader DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# target name → library it links. The studies targets are added once their parser is
# declared in the studies headers.
set(AUVDX_FUZZ_TARGETS vehicle gains scenario)
set(AUVDX_FUZZ_LIB_vehicle auvdx::core)
set(AUVDX_FUZZ_LIB_gains auvdx::core)
set(AUVDX_FUZZ_LIB_scenario auvdx::core)
if(TARGET auvdx::tuning)
  list(APPEND AUVDX_FUZZ_TARGETS space)
  set(AUVDX_FUZZ_LIB_space auvdx::tuning)
endif()
set(AUVDX_FUZZ_STUDIES_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/../../studies/include/auvdx/studies)
function(auvdx_fuzz_if_declared target function)
  if(NOT TARGET auvdx::studies OR NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cpp)
    return()
  endif()
  file(GLOB headers ${AUVDX_FUZZ_STUDIES_INCLUDE}/*.hpp ${AUVDX_FUZZ_STUDIES_INCLUDE}/*/*.hpp)
  foreach(h ${headers})
    file(STRINGS ${h} hit REGEX "${function}\\(")
    if(hit)
      set(AUVDX_FUZZ_TARGETS ${AUVDX_FUZZ_TARGETS} ${target} PARENT_SCOPE)
      set(AUVDX_FUZZ_LIB_${target} auvdx::studies PARENT_SCOPE)
      return()
    endif()
  endforeach()
endfunction()
auvdx_fuzz_if_declared(paper_table parse_paper_table)
auvdx_fuzz_if_declared(outcome decode_outcome)
auvdx_fuzz_if_declared(report report_figure_script)
auvdx_fuzz_if_declared(store_record RecordReader)
auvdx_fuzz_if_declared(store_merge merge_arguments)

set(AUVDX_FUZZ_BUILT)
foreach(t ${AUVDX_FUZZ_TARGETS})
  add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${t} PRIVATE ${AUVDX_FUZZ_LIB_${t}} auvdx_warnings)
  target_compile_definitions(fuzz_replay_${t} PRIVATE AUVDX_DATA_DIR="${AUVDX_FUZZ_DATA_DIR}")
  add_test(NAME fuzz_replay_${t}
           COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
                   ${CMAKE_CURRENT_SOURCE_DIR}/findings/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 600 LABELS fuzz)
  if(AUVDX_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE ${AUVDX_FUZZ_LIB_${t}} auvdx_warnings)
    target_compile_definitions(fuzz_${t} PRIVATE AUVDX_DATA_DIR="${AUVDX_FUZZ_DATA_DIR}")
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    list(APPEND AUVDX_FUZZ_BUILT fuzz_${t})
  endif()
endforeach()
# The store's metadata target writes its synthetic shard store with SQLite itself.
if(TARGET fuzz_replay_store_merge)
  find_package(SQLite3 REQUIRED)
  target_link_libraries(fuzz_replay_store_merge PRIVATE SQLite::SQLite3)
  if(AUVDX_FUZZ)
    target_link_libraries(fuzz_store_merge PRIVATE SQLite::SQLite3)
  endif()
endif()
if(AUVDX_FUZZ)
  add_custom_target(fuzz_all DEPENDS ${AUVDX_FUZZ_BUILT})
endif()
