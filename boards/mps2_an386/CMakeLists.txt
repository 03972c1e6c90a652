# The Cortex-M4 image for qemu's mps2-an386: the firmware core, the board's startup, UART and
# SysTick, and a link that enforces the budget (mps2_an386.ld) and refuses any soft-float or
# heap helper (check_image.cmake). Built by the arm-none-eabi preset (tools/mcu.sh).
add_executable(vimu_mcu_mps2_an386 main.cpp startup.cpp)
target_link_libraries(vimu_mcu_mps2_an386 PRIVATE vimu_board_common vimu_firmware vimu_protocol vimu_warnings)
target_compile_options(vimu_mcu_mps2_an386 PRIVATE ${VIMU_EMBEDDED_FLAGS})
set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
target_link_options(vimu_mcu_mps2_an386 PRIVATE -T${_ld} -Wl,-Map=$<TARGET_FILE:vimu_mcu_mps2_an386>.map
                    -Wl,--print-memory-usage)
# With link-time optimization (the preset's) the code is generated at the link: the call graph
# for the stack bound comes from there (<image>.ltrans*.ci beside the ELF).
if(CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  target_link_options(vimu_mcu_mps2_an386 PRIVATE -fstack-usage -fcallgraph-info=su)
endif()
set_target_properties(vimu_mcu_mps2_an386 PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld})
add_custom_command(TARGET vimu_mcu_mps2_an386 POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:vimu_mcu_mps2_an386>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake
  VERBATIM)
