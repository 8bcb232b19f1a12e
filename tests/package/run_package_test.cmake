# Driver of the package_consumer test (see CMakeLists.txt beside it).
#   -DBUILD_DIR=<auvdx build> -DEXAMPLES_DIR=<studies/examples> -DCONFIG=<build type>
#   -DSTUDIES_CONSUMER_DIR=<tests/package/studies_in_code, empty when studies is not built>
#   -DDATA_DIR=<the bundled data/>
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

# Runs one step in the directory `dir`; fails with its output unless it exits 0. Its stdout
# is left in `step_out`.
function(step_in dir name)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${dir}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  if(NOT rc EQUAL 0)
    fail("${name} failed (${rc}):\n${ARGN}\n--- stdout\n${out}\n--- stderr\n${err}")
  endif()
  message(STATUS "${name}: ok (${dt} s)")
  set(step_out "${out}" PARENT_SCOPE)
endfunction()
# The same in the working directory of this script.
function(step name)
  step_in(${CMAKE_CURRENT_BINARY_DIR} ${name} ${ARGN})
  set(step_out "${step_out}" PARENT_SCOPE)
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
set(installed include/auvdx/auvdx.hpp include/auvdx/version.hpp include/auvdx/core/run.hpp
    include/auvdx/tuning/tuner.hpp lib/cmake/auvdx/auvdxConfig.cmake
    lib/cmake/auvdx/auvdxConfigVersion.cmake)
if(STUDIES_CONSUMER_DIR)
  list(APPEND installed include/auvdx/studies/sweep.hpp include/auvdx/studies/common/settings.hpp
       lib/cmake/auvdx/auvdx-studies-targets.cmake)
endif()
foreach(f IN LISTS installed)
  if(NOT EXISTS ${prefix}/${f})
    fail("install: ${prefix}/${f} is missing")
  endif()
endforeach()
# Only the three libraries are exported: the SIMD layer and the warning flags stay inside the
# build.
file(GLOB exported ${prefix}/lib/cmake/auvdx/auvdx-*-targets.cmake)
foreach(f IN LISTS exported)
  file(READ ${f} text)
  if(text MATCHES "lanes|auvdx_warnings")
    fail("install: ${f} refers to a target internal to the build")
  endif()
endforeach()

# find_package's answers on the installed config: a probe project asks for a version and
# components and prints which auvdx targets it got.
file(WRITE ${work}/probe/CMakeLists.txt [=[
cmake_minimum_required(VERSION 3.22)
project(probe LANGUAGES CXX)
find_package(auvdx ${REQ_VERSION} REQUIRED COMPONENTS ${REQ_COMPONENTS})
foreach(t core tuning studies)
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
probe("unknown component" FALSE 0.3 "core;nope")
expect("unknown component" "${probe_out}" "has no component 'nope'"
       "components: core, tuning, studies")
probe("version 0.4" FALSE 0.4 "core")
expect("version 0.4" "${probe_out}" "auvdxConfig.cmake, version: ${EXPECT_VERSION}")
probe("version 0.1" FALSE 0.1 "core")
probe("core only" TRUE 0.3 "core")
expect("core only" "${probe_out}" "probe: target auvdx::core")
if(probe_out MATCHES "probe: target auvdx::(tuning|studies)")
  fail("core only: auvdx::tuning or auvdx::studies was defined without being asked for")
endif()
probe("tuning only" TRUE 0.3.0 "tuning")
expect("tuning only" "${probe_out}" "probe: target auvdx::core" "probe: target auvdx::tuning")
if(probe_out MATCHES "probe: target auvdx::studies")
  fail("tuning only: auvdx::studies was defined without being asked for")
endif()
if(STUDIES_CONSUMER_DIR)
  # studies brings the components it builds on, whatever order they are asked in.
  probe("studies only" TRUE 0.3 "studies")
  expect("studies only" "${probe_out}" "probe: target auvdx::core" "probe: target auvdx::tuning"
         "probe: target auvdx::studies")
  probe("studies first" TRUE 0.3 "studies;tuning;core")
  expect("studies first" "${probe_out}" "probe: target auvdx::studies")
  probe("no components" TRUE 0.3 "")
  expect("no components" "${probe_out}" "probe: target auvdx::core"
         "probe: target auvdx::tuning" "probe: target auvdx::studies")
else()
  probe("studies not built" FALSE 0.3 "studies")
  expect("studies not built" "${probe_out}" "component 'studies' is not installed")
endif()

# A consumer sees only the prefix (and the system's own packages; the oneTBB of this build,
# which differs from the system's in a ThreadSanitizer build). Configures and builds the
# project in `source` into `binary`.
function(build_consumer name source binary)
  set(configure_args -S ${source} -B ${binary} -G ${GENERATOR}
      -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
      -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DTBB_DIR=${TBB_DIR})
  if(LAUNCHER)
    list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
  endif()
  step("configure ${name}" ${CMAKE_COMMAND} ${configure_args})
  file(STRINGS ${binary}/CMakeCache.txt auvdx_dir REGEX "^auvdx_DIR:")
  if(NOT auvdx_dir MATCHES "=${prefix}/")
    fail("${name} found auvdx outside the prefix ${prefix}: ${auvdx_dir}")
  endif()
  step("build ${name}" ${CMAKE_COMMAND} --build ${binary} --config ${CONFIG} -j2)
endfunction()
build_consumer("examples" ${EXAMPLES_DIR} ${consumer})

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

if(NOT STUDIES_CONSUMER_DIR)
  file(REMOVE_RECURSE "${work}")
  return()
endif()

# The studies library from code: a sweep, a Monte Carlo and a Sobol study with no store
# directory, run in an empty directory that must stay empty.
build_consumer("studies consumer" ${STUDIES_CONSUMER_DIR} ${work}/studies-build)
file(MAKE_DIRECTORY ${work}/run)
step_in(${work}/run "studies_in_code" ${work}/studies-build/studies_in_code ${DATA_DIR})
set(studies_out "${step_out}")
message(STATUS "studies_in_code printed:\n${studies_out}")
file(GLOB left RELATIVE ${work}/run LIST_DIRECTORIES true ${work}/run/*)
if(left)
  fail("studies_in_code wrote into its working directory: ${left}")
endif()

# A number printed as %.6f, in millionths (an integer CMake can compare).
function(millionths out text)
  if(NOT text MATCHES "^(-?)([0-9]+)\\.([0-9][0-9][0-9][0-9][0-9][0-9])$")
    fail("studies_in_code: '${text}' is not a finite number with six decimals")
  endif()
  set(sign "${CMAKE_MATCH_1}")
  math(EXPR v "${CMAKE_MATCH_2} * 1000000")
  string(REGEX REPLACE "^0+([0-9])" "\\1" frac "${CMAKE_MATCH_3}")
  math(EXPR v "${v} + ${frac}")
  if(sign)
    math(EXPR v "0 - ${v}")
  endif()
  set(${out} ${v} PARENT_SCOPE)
endfunction()
set(num "-?[0-9]+\\.[0-9]+")

# Sweep: 3 x 2 CG points, QV and CL. Each envelope holds exactly the rows that meet the
# threshold; the threshold lies between the runs' values, so an envelope is neither empty nor
# the whole grid, and such an envelope on a grid has a boundary.
expect("studies_in_code" "${studies_out}" "auvdx ${EXPECT_VERSION}\n"
       "sweep: 6 points, 2 controllers, 12 rows\n"
       "sweep row 11: status ok, RMS_e_L = ${num} m\n")
set(partial 0)
foreach(c qv cl)
  if(NOT studies_out MATCHES "sweep envelope ${c}: count ([0-9]+), rows meeting ([0-9]+), boundary ([0-9]+)\n")
    fail("studies_in_code: no envelope line for ${c}:\n${studies_out}")
  endif()
  set(count ${CMAKE_MATCH_1})
  set(meeting ${CMAKE_MATCH_2})
  set(boundary ${CMAKE_MATCH_3})
  if(NOT count EQUAL meeting OR boundary GREATER count OR count GREATER 6)
    fail("studies_in_code: envelope ${c}: count ${count}, rows meeting ${meeting}, boundary ${boundary}")
  endif()
  if(count GREATER 0 AND count LESS 6)
    math(EXPR partial "${partial} + 1")
    if(boundary EQUAL 0)
      fail("studies_in_code: envelope ${c} of ${count} of 6 points has no boundary")
    endif()
  endif()
endforeach()
if(partial EQUAL 0)
  fail("studies_in_code: every envelope is empty or the whole grid:\n${studies_out}")
endif()

# Monte Carlo: 8 draws, every draw counted once; P(failure) = failed / (ok + diverged) inside
# its interval, within [0, 1]. The threshold lies between the draws' values: some fail, some
# do not.
if(NOT studies_out MATCHES "montecarlo qv: ([0-9]+) draws, ok ([0-9]+), diverged ([0-9]+), infeasible ([0-9]+), failed ([0-9]+)\n")
  fail("studies_in_code: no Monte Carlo counts:\n${studies_out}")
endif()
set(draws ${CMAKE_MATCH_1})
set(ok ${CMAKE_MATCH_2})
set(diverged ${CMAKE_MATCH_3})
set(infeasible ${CMAKE_MATCH_4})
set(failed ${CMAKE_MATCH_5})
math(EXPR counted "${ok} + ${diverged} + ${infeasible}")
math(EXPR feasible "${ok} + ${diverged}")
if(NOT draws EQUAL 8 OR NOT counted EQUAL draws)
  fail("studies_in_code: ${draws} draws but ok + diverged + infeasible = ${counted}")
endif()
if(failed EQUAL 0 OR NOT failed LESS feasible)
  fail("studies_in_code: ${failed} of ${feasible} feasible draws failed (expected some, not all)")
endif()
if(NOT studies_out MATCHES "montecarlo qv: P\\(failure\\) = (${num}) \\[(${num}), (${num})\\]\n")
  fail("studies_in_code: no P(failure) line:\n${studies_out}")
endif()
millionths(p ${CMAKE_MATCH_1})
millionths(p_lo ${CMAKE_MATCH_2})
millionths(p_hi ${CMAKE_MATCH_3})
math(EXPR p_expected "(${failed} * 2000000 + ${feasible}) / (2 * ${feasible})")
if(NOT p EQUAL p_expected)
  fail("studies_in_code: P(failure) ${p} millionths, ${failed}/${feasible} is ${p_expected}")
endif()
if(p_lo LESS 0 OR p LESS p_lo OR p_hi LESS p OR p_hi GREATER 1000000 OR NOT p_lo LESS p_hi)
  fail("studies_in_code: P(failure) interval [${p_lo}, ${p_hi}] millionths around ${p}")
endif()

# Sobol: one controller, N = 16 base rows, N (d + 2) runs, one line per factor of the
# uncertainty file with finite S1 and ST (Jansen's ST is a mean of squares: never negative).
if(NOT studies_out MATCHES "sobol: ([0-9]+) factors, 16 samples, ([0-9]+) runs, 1 results\n")
  fail("studies_in_code: no Sobol summary line:\n${studies_out}")
endif()
set(factors ${CMAKE_MATCH_1})
set(runs ${CMAKE_MATCH_2})
math(EXPR runs_expected "16 * (${factors} + 2)")
if(NOT factors EQUAL 6 OR NOT runs EQUAL runs_expected)
  fail("studies_in_code: ${factors} factors and ${runs} runs (expected 6 and ${runs_expected})")
endif()
set(interval "\\[${num}, ${num}\\]")
foreach(f x_g z_g added_mass.X_udot_kg added_mass.N_rdot_kg_m2 damping_linear.N_r_Nms W)
  string(REPLACE "." "\\." f_re "${f}")
  expect("studies_in_code" "${studies_out}"
         "sobol qv RMS_e_L ${f_re}: S1 = ${num} ${interval}, ST = [0-9]+\\.[0-9]+ ${interval}\n")
endforeach()
string(REGEX MATCHALL "sobol qv RMS_e_L [^:\n]+: S1 = " sobol_lines "${studies_out}")
list(LENGTH sobol_lines n_sobol)
if(NOT n_sobol EQUAL factors)
  fail("studies_in_code: ${n_sobol} Sobol lines for ${factors} factors")
endif()

file(REMOVE_RECURSE "${work}")
