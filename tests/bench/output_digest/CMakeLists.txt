# firmware_output_digest and its twin on the portable 128-bit arithmetic with the MCU's build
# options: what tools/compare-output.sh compares between two builds.
add_executable(firmware_output_digest ${CMAKE_CURRENT_LIST_DIR}/firmware_output_digest.cpp)
target_link_libraries(firmware_output_digest PRIVATE vimu_board_common vimu_firmware vimu_warnings)
if(TARGET vimu_board_common_portable)
  add_executable(firmware_output_digest_portable ${CMAKE_CURRENT_LIST_DIR}/firmware_output_digest.cpp)
  target_link_libraries(firmware_output_digest_portable PRIVATE vimu_board_common_portable vimu_warnings)
endif()
