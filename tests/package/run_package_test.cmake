# Driver of the package_consumer test (see CMakeLists.txt beside it).
#   -DBUILD_DIR=<auvdx build> -DEXAMPLES_DIR=<studies/examples> -DCONFIG=<build type>
#   -DCXX_COMPILER=<c++> -DLAUNCHER=<ccache or empty> -DGENERATOR=<generator>
#   -DEXPECT_VERSION=<project version> -DTBB_DIR=<the oneTBB package this build used>
# Fails on the first step that fails; the temporary directory is removed in every case.
cmake_minimum_required(VERSION 3.22)
if(NOT CONFIG)
  set(CONFIG Release)
endif()

# A unique work directory: <tmp>/auvdx-package-XXXXXX (mktemp creates it atomically).
if(DEFINED ENV{TMPDIR} AND IS_DIRECTORY "$ENV{TMPDIR}")
  set(tmp_root "$ENV{TMPDIR}")
else()
  set(tmp_root /tmp)
endif()
execute_process(COMMAND mktemp -d "${tmp_root}/auvdx-package-XXXXXX"
                OUTPUT_VARIABLE work OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT IS_DIRECTORY "${work}")
  message(FATAL_ERROR "cannot create a temporary directory under ${tmp_root}")
endif()
set(prefix ${work}/prefix)
set(consumer ${work}/build)

function(fail what)
  file(REMOVE_RECURSE "${work}")
  message(FATAL_ERROR "package test: ${what}")
endfunction()

# Runs one step; fails with its output unless it exits 0. Its stdout is left in `step_out`.
function(step name)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  if(NOT rc EQUAL 0)
    fail("${name} failed (${rc}):\n${ARGN}\n--- stdout\n${out}\n--- stderr\n${err}")
  endif()
  message(STATUS "${name}: ok (${dt} s)")
  set(step_out "${out}" PARENT_SCOPE)
endfunction()

# Fails unless `text` matches every regular expression given.
function(expect name text)
  foreach(re IN LISTS ARGN)
    if(NOT text MATCHES "${re}")
      fail("${name}: output does not match '${re}':\n${text}")
    endif()
  endforeach()
endfunction()

step("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --config ${CONFIG})
foreach(f include/auvdx/auvdx.hpp include/auvdx/version.hpp include/auvdx/core/run.hpp
          include/auvdx/tuning/tuner.hpp lib/cmake/auvdx/auvdxConfig.cmake
          lib/cmake/auvdx/auvdxConfigVersion.cmake)
  if(NOT EXISTS ${prefix}/${f})
    fail("install: ${prefix}/${f} is missing")
  endif()
endforeach()

# find_package's answers on the installed config: a probe project asks for a version and
# components and prints which auvdx targets it got.
file(WRITE ${work}/probe/CMakeLists.txt [=[
cmake_minimum_required(VERSION 3.22)
project(probe LANGUAGES CXX)
find_package(auvdx ${REQ_VERSION} REQUIRED COMPONENTS ${REQ_COMPONENTS})
foreach(t core tuning)
  if(TARGET auvdx::${t})
    message(STATUS "probe: target auvdx::${t}")
  endif()
endforeach()
]=])
# Runs the probe; `expect_ok` TRUE/FALSE; the configure output is left in `probe_out`.
function(probe name expect_ok version components)
  file(REMOVE_RECURSE ${work}/probe-build)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${work}/probe -B ${work}/probe-build
                          -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
                          -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
                          -DTBB_DIR=${TBB_DIR} -DREQ_VERSION=${version} "-DREQ_COMPONENTS=${components}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(expect_ok AND NOT rc EQUAL 0)
    fail("probe ${name}: find_package failed:\n${out}\n${err}")
  elseif(NOT expect_ok AND rc EQUAL 0)
    fail("probe ${name}: find_package succeeded but should fail:\n${out}")
  endif()
  message(STATUS "probe ${name}: ok")
  set(probe_out "${out}${err}" PARENT_SCOPE)
endfunction()
probe("unknown component" FALSE 0.2 "core;nope")
expect("unknown component" "${probe_out}" "has no component 'nope'" "components: core, tuning")
probe("version 0.3" FALSE 0.3 "core")
expect("version 0.3" "${probe_out}" "auvdxConfig.cmake, version: ${EXPECT_VERSION}")
probe("version 0.1" FALSE 0.1 "core")
probe("core only" TRUE 0.2 "core")
expect("core only" "${probe_out}" "probe: target auvdx::core")
if(probe_out MATCHES "probe: target auvdx::tuning")
  fail("core only: auvdx::tuning was defined without being asked for")
endif()
probe("tuning only" TRUE 0.2.0 "tuning")
expect("tuning only" "${probe_out}" "probe: target auvdx::core" "probe: target auvdx::tuning")

# The consumer sees only the prefix (and the system's own packages; the oneTBB of this build,
# which differs from the system's in a ThreadSanitizer build).
set(configure_args -S ${EXAMPLES_DIR} -B ${consumer} -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DTBB_DIR=${TBB_DIR})
if(LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
step("configure examples" ${CMAKE_COMMAND} ${configure_args})
file(STRINGS ${consumer}/CMakeCache.txt auvdx_dir REGEX "^auvdx_DIR:")
if(NOT auvdx_dir MATCHES "=${prefix}/")
  fail("the examples found auvdx outside the prefix ${prefix}: ${auvdx_dir}")
endif()
step("build examples" ${CMAKE_COMMAND} --build ${consumer} --config ${CONFIG} -j2)

step("example simulate_in_code" ${consumer}/simulate_in_code)
expect("simulate_in_code" "${step_out}"
       "auvdx ${EXPECT_VERSION}"
       "status: ok"
       "QV RMS_e_L = [0-9.]+ m"
       "CL RMS_e_L = [0-9.]+ m"
       "CG moved: RMS_e_L changed")
message(STATUS "simulate_in_code printed:\n${step_out}")

step("example tune_in_code" ${consumer}/tune_in_code)
expect("tune_in_code" "${step_out}"
       "auvdx ${EXPECT_VERSION}"
       "start cost = [0-9.]+"
       "final cost = [0-9.]+"
       "evaluations = [0-9]+"
       "improved: yes")
message(STATUS "tune_in_code printed:\n${step_out}")

file(REMOVE_RECURSE "${work}")
