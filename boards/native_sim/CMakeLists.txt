# vimu_native_sim: the core on the PC writing the serial stream to stdout (no OS timing).
# The _portable twin uses the 32-bit cores' wide integers and the Cortex-M stream pool, so
# the tests compare both arithmetic paths and the MCU configuration on x86, byte for byte.
add_executable(vimu_native_sim main.cpp)
target_link_libraries(vimu_native_sim PRIVATE vimu_board_common vimu_warnings)
if(TARGET vimu_firmware_portable)
  vimu_add_board_common(vimu_board_common_portable vimu_firmware_portable)
  add_executable(vimu_native_sim_portable main.cpp)
  target_link_libraries(vimu_native_sim_portable PRIVATE vimu_board_common_portable vimu_warnings)
endif()
