# ThreadSanitizer needs a oneTBB built with -fsanitize=thread (included from the top-level
# CMakeLists.txt when AUVDX_SANITIZE=thread).
#
# Debian's libtbb.so is not instrumented: it hands a task from the spawning thread to a worker,
# and the worker's completion back to the waiting thread, through atomics TSan cannot see, so
# every parallel_for is reported as a race between the code before it, its body and the code
# after it. With an instrumented libtbb those hand-offs are visible and no suppression is needed.
#
# Either pass -DTBB_DIR=<prefix>/lib/cmake/TBB of such a build, or the oneTBB sources of the
# installed version (Debian bookworm: 2021.8, `apt-get source onetbb`) as
# -DAUVDX_TBB_SOURCE_DIR=<dir>; they are then built once, at configure time, into
# <build>/_tbb-tsan.
set(AUVDX_TBB_SOURCE_DIR "" CACHE PATH "oneTBB sources to build with -fsanitize=thread (AUVDX_SANITIZE=thread)")

if(AUVDX_TBB_SOURCE_DIR)
  set(_tsan_tbb_prefix ${PROJECT_BINARY_DIR}/_tbb-tsan)
  if(NOT EXISTS ${_tsan_tbb_prefix}/lib/cmake/TBB/TBBConfig.cmake)
    message(STATUS "Building oneTBB with -fsanitize=thread from ${AUVDX_TBB_SOURCE_DIR}")
    set(_tsan_tbb_args -S ${AUVDX_TBB_SOURCE_DIR} -B ${PROJECT_BINARY_DIR}/_tbb-tsan-build
        -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
        -DCMAKE_INSTALL_PREFIX=${_tsan_tbb_prefix} -DCMAKE_INSTALL_LIBDIR=lib
        -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF
        -DTBBMALLOC_BUILD=OFF)
    if(CMAKE_CXX_COMPILER_LAUNCHER)
      list(APPEND _tsan_tbb_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
    endif()
    foreach(_step "${_tsan_tbb_args}" "--build;${PROJECT_BINARY_DIR}/_tbb-tsan-build;-j2"
                  "--install;${PROJECT_BINARY_DIR}/_tbb-tsan-build")
      execute_process(COMMAND ${CMAKE_COMMAND} ${_step} RESULT_VARIABLE _rc
                      OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
      if(NOT _rc EQUAL 0)
        message(FATAL_ERROR "building oneTBB with -fsanitize=thread failed:\n${_out}")
      endif()
    endforeach()
  endif()
  set(TBB_DIR ${_tsan_tbb_prefix}/lib/cmake/TBB CACHE PATH "oneTBB package (instrumented)" FORCE)
endif()

find_package(TBB REQUIRED)
get_target_property(_tsan_tbb_lib TBB::tbb IMPORTED_LOCATION_RELWITHDEBINFO)
if(NOT _tsan_tbb_lib)
  get_target_property(_tsan_tbb_lib TBB::tbb LOCATION)
endif()
execute_process(COMMAND nm -D ${_tsan_tbb_lib} OUTPUT_VARIABLE _tsan_tbb_syms ERROR_QUIET)
if(NOT _tsan_tbb_syms MATCHES "__tsan_")
  message(FATAL_ERROR
          "AUVDX_SANITIZE=thread: ${_tsan_tbb_lib} is not built with -fsanitize=thread, so TSan "
          "would report every TBB task hand-off as a race. Pass -DAUVDX_TBB_SOURCE_DIR=<oneTBB "
          "sources> (built here once) or -DTBB_DIR=<instrumented oneTBB>/lib/cmake/TBB.")
endif()
message(STATUS "ThreadSanitizer build with the instrumented oneTBB ${_tsan_tbb_lib}")
