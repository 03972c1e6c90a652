# The embedded guard: code that would run on a microcontroller (protocol, firmware) is
# built without exceptions, RTTI or floating-point registers, so any float fails the build.
# GCC supports -mgeneral-regs-only on x86-64; clang 14 rejects libstdc++ headers under it,
# so clang builds (fuzzers) keep the other two flags and the GCC build is the guard.
include(CheckCXXSourceCompiles)

# vimu_embedded_target(<target>): apply the guard to a library of the embedded layers.
function(vimu_embedded_target target)
  target_compile_options(${target} PRIVATE ${VIMU_EMBEDDED_FLAGS})
endfunction()

set(VIMU_EMBEDDED_FLAGS -fno-exceptions -fno-rtti)
if(VIMU_MCU)
  # The microcontroller build: soft float (the toolchain file), and the image's link check
  # (boards/mps2_an386/check_image.cmake) refuses every float helper instead; the call graph
  # for the stack bound (boards/mps2_an386/stack_bound.py).
  list(APPEND VIMU_EMBEDDED_FLAGS -fstack-usage -fcallgraph-info=su)
  return()
endif()
set(CMAKE_REQUIRED_FLAGS "-mgeneral-regs-only")
check_cxx_source_compiles("#include <array>\nint main(){std::array<int,2> a{1,2};return a[0]-1;}"
  VIMU_HAVE_GENERAL_REGS_ONLY)
unset(CMAKE_REQUIRED_FLAGS)
if(VIMU_HAVE_GENERAL_REGS_ONLY)
  # Without vector registers GCC copies and clears structs of a few hundred bytes (a step's bias
  # states, the truth) with `rep movs`/`rep stos`, whose start-up cost on this class of x86 was
  # 10 % of a firmware step (tools/bench-firmware.sh: course 332 -> 298 ns); plain moves instead.
  list(APPEND VIMU_EMBEDDED_FLAGS -mgeneral-regs-only -mstringop-strategy=unrolled_loop)
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  message(FATAL_ERROR "GCC without -mgeneral-regs-only: the firmware float guard cannot be applied")
else()
  message(STATUS "vimu: ${CMAKE_CXX_COMPILER_ID} cannot use -mgeneral-regs-only; float guard is the GCC build's")
endif()

# Proof that the guard bites: a translation unit using double must fail to compile with
# the embedded flags. Checked at configure time so a toolchain change cannot silently lose it.
if(VIMU_HAVE_GENERAL_REGS_ONLY)
  string(REPLACE ";" " " _vimu_flags "${VIMU_EMBEDDED_FLAGS}")
  set(CMAKE_REQUIRED_FLAGS "${_vimu_flags}")
  check_cxx_source_compiles("int scale(int x){double d=x;return static_cast<int>(d*1.5);}\nint main(){return scale(2)-3;}"
    VIMU_FLOAT_COMPILES_UNDER_GUARD)
  unset(CMAKE_REQUIRED_FLAGS)
  if(VIMU_FLOAT_COMPILES_UNDER_GUARD)
    message(FATAL_ERROR "the embedded guard is broken: double compiled with ${_vimu_flags}")
  endif()
  message(STATUS "vimu: embedded guard verified (double is rejected under ${_vimu_flags})")
endif()

