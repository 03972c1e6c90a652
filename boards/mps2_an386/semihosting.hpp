#pragma once
// Arm semihosting, used for one thing only: ending the run with an exit code (qemu
// -semihosting exits with it). SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit.
#include <cstdint>

namespace vimu::boards::mps2_an386 {

[[noreturn]] inline void semihosting_exit(std::uint32_t code) {
  constexpr std::uint32_t kSysExitExtended = 0x20U;
  constexpr std::uint32_t kApplicationExit = 0x20026U;
  const std::uint32_t block[2] = {kApplicationExit, code};
  register std::uint32_t operation asm("r0") = kSysExitExtended;
  register const std::uint32_t* argument asm("r1") = block;
  asm volatile("bkpt 0xab" : : "r"(operation), "r"(argument) : "memory");
  for (;;) {
  }
}

}  // namespace vimu::boards::mps2_an386
