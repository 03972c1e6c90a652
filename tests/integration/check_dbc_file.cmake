# The committed DBC equals `vimu dbc` for the default profile.
execute_process(COMMAND ${VIMU} dbc OUTPUT_VARIABLE generated RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "vimu dbc failed")
endif()
file(READ ${DBC} committed)
if(NOT generated STREQUAL committed)
  message(FATAL_ERROR "${DBC} differs from `vimu dbc`; regenerate it with: vimu dbc -o protocol/vimu.dbc")
endif()
