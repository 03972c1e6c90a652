# vimu_board_common: what every board shares (the settings text -> ImuConfig). Firmware and
# protocol only, built with the embedded guard: it runs on the microcontroller too.
function(vimu_add_board_common target firmware)
  add_library(${target} STATIC ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/src/board_settings.cpp)
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/include)
  target_link_libraries(${target} PUBLIC ${firmware} vimu_protocol PRIVATE vimu_warnings)
  vimu_embedded_target(${target})
endfunction()
vimu_add_board_common(vimu_board_common vimu_firmware)
