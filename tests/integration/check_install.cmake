# Install the build tree into a scratch prefix and build a consumer project against it.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
  RESULT_VARIABLE status OUTPUT_QUIET)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "cmake --install failed")
endif()
foreach(expected bin/vimu share/vimu/vimu.dbc include/vimu/host/units.hpp include/vimu/protocol/classic.hpp)
  if(NOT EXISTS ${WORK_DIR}/prefix/${expected})
    message(FATAL_ERROR "install is missing ${expected}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
  -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "consumer configure (find_package(vimu)) failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "consumer build failed")
endif()
execute_process(COMMAND ${WORK_DIR}/build/vimu_consumer RESULT_VARIABLE status OUTPUT_VARIABLE output)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "consumer program failed: ${output}")
endif()
message(STATUS "consumer says: ${output}")
execute_process(COMMAND ${WORK_DIR}/build/vimu_daemon_consumer RESULT_VARIABLE status OUTPUT_VARIABLE output)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "daemon consumer program failed: ${output}")
endif()
message(STATUS "daemon consumer says: ${output}")

# The installed vimu runs the installed plot scripts (found beside its binary, not at the
# configure-time prefix or in the source tree): a marker line put into the installed copy
# must run.
set(prefix ${WORK_DIR}/prefix)
file(READ ${prefix}/share/vimu/allan_plot.py script)
file(WRITE ${prefix}/share/vimu/allan_plot.py
  "import sys\nopen(sys.argv[2] + '.installed-script-ran', 'w').close()\nsys.exit(0)\n${script}")
execute_process(COMMAND ${prefix}/bin/vimu emulate --fast --duration 20 --link candump:${WORK_DIR}/static.log
  RESULT_VARIABLE status OUTPUT_QUIET ERROR_QUIET)
execute_process(COMMAND ${prefix}/bin/vimu allan ${WORK_DIR}/static.log --plot ${WORK_DIR}/allan.png
  RESULT_VARIABLE status OUTPUT_QUIET ERROR_VARIABLE errors)
if(NOT status EQUAL 0 OR NOT EXISTS ${WORK_DIR}/allan.png.installed-script-ran)
  message(FATAL_ERROR "the installed vimu did not run the installed allan_plot.py (status ${status}): ${errors}")
endif()
message(STATUS "the installed vimu runs its installed plot script")
