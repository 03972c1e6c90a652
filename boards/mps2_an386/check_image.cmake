# The ARM side of the embedded guard, run after every link of the image: no soft-float helper
# (any float or double in the firmware would call one: the image is built -mfloat-abi=soft)
# and no heap (malloc, operator new, sbrk). Fails the build naming the symbols.
# Usage: cmake -DNM=arm-none-eabi-nm -DELF=image.elf -P check_image.cmake
execute_process(COMMAND ${NM} -A ${ELF} OUTPUT_VARIABLE symbols RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "check_image: ${NM} failed on ${ELF}")
endif()
set(forbidden "")
string(REGEX MATCHALL "[^\n]* [A-Za-z] (__aeabi_[fd][a-z0-9_]*|__(add|sub|mul|div|neg|eq|ne|lt|le|gt|ge|un|cmp)[sd]f[23]|__(float|fix|fixuns|extend|trunc)[a-z]*[sd]f[a-z0-9]*|malloc|calloc|realloc|free|_sbrk|_sbrk_r|_Znwj|_Znaj|_Znwm|_Znam)\n"
       found "${symbols}\n")
if(found)
  string(REPLACE "\n" "; " found "${found}")
  message(FATAL_ERROR "check_image: ${ELF} references floating-point or heap code: ${found}")
endif()
message(STATUS "check_image: ${ELF}: no floating-point and no heap symbols")
