# Browser checks of the HTML reports: every report the tool writes is opened in
# headless Chromium (Debian package `chromium`, installed by .ci/setup) and must show every
# image, have no broken or external link and raise no console error. The checker is
# browser_check.py (Python 3 standard library only, DevTools protocol over a pipe).
# Without Chromium these tests FAIL (they never skip): CI installs it.

# Debian's own interpreter (installed by .ci/setup), not a shim of a per-user Python manager.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 COMPONENTS Interpreter)

set(AUVDX_BROWSER_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py)

if(Python3_Interpreter_FOUND)
  # Writes the reports of reproduce, tune (plain and robust, with its Monte Carlo page),
  # sweep + report, montecarlo, sensitivity (local, morris, sobol) and a sweep report with
  # the derivative maps of sensitivity --grid into a temporary directory and checks every
  # HTML file they contain; prints one summary line per page.
  add_test(NAME browser_reports
           COMMAND Python3::Interpreter ${AUVDX_BROWSER_CHECK} --total-timeout 540
                   reports --auvdx $<TARGET_FILE:auvdx> --data ${PROJECT_SOURCE_DIR}/data)
  # The checker itself: pages with a missing image, a broken link, an external link, a
  # console error, an exception... must each be rejected for that defect, and a clean page
  # accepted, so a checker that accepts (or rejects) everything fails.
  add_test(NAME browser_checker_self_test
           COMMAND Python3::Interpreter ${AUVDX_BROWSER_CHECK} --total-timeout 240 self-test)
else()
  foreach(name browser_reports browser_checker_self_test)
    add_test(NAME ${name}
             COMMAND ${CMAKE_COMMAND}
                     "-DMESSAGE=${name} needs a Python 3 interpreter (3.8 or newer) to drive Chromium; run .ci/setup"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/fail.cmake)
  endforeach()
endif()

set_tests_properties(browser_reports PROPERTIES TIMEOUT 600 LABELS browser)
set_tests_properties(browser_checker_self_test PROPERTIES TIMEOUT 300 LABELS browser)
