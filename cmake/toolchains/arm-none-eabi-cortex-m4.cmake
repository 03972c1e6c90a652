# Cortex-M4 (ARMv7E-M), bare metal, Debian's gcc-arm-none-eabi + newlib-nano. Soft float on
# purpose: the M4F's FPU is not used, so any float or double the firmware did use would become
# a libgcc __aeabi_f*/__aeabi_d* call, which the board's link check refuses (the ARM side of the
# float guard; -mgeneral-regs-only is the x86 side).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)  # no startup code for try-run executables

set(VIMU_MCU_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft")
# -fno-tree-loop-distribute-patterns: a short copy loop stays a loop instead of a call to the C
# library's memmove (256 B of flash for the output filter's 3-word shift).
set(CMAKE_CXX_FLAGS_INIT "${VIMU_MCU_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-threadsafe-statics -fno-use-cxa-atexit -fno-tree-loop-distribute-patterns")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${VIMU_MCU_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
