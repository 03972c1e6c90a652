// Reset and the vector table of the Cortex-M4: copy .data, clear .bss, paint the stack (so
// that the run can report how deep it went), run constructors, call the board's main. The handlers the
// image uses are SysTick (the sample tick) and HardFault (reported, then exit).
#include <cstddef>
#include <cstdint>

#include "registers.hpp"
#include "semihosting.hpp"
#include "startup.hpp"
#include "uart.hpp"

extern "C" {
extern std::uint32_t __data_start[], __data_end[], __data_load[], __bss_start[], __bss_end[];
extern std::uint32_t __stack_bottom[], __stack_top[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
void vimu_reset_handler();
void vimu_hard_fault_handler();
}

namespace vimu::boards::mps2_an386 {
inline constexpr std::uint32_t kStackPaint = 0x5AC3A5C3U;

std::size_t stack_high_water_bytes() {
  const std::uint32_t* word = __stack_bottom;
  while (word < __stack_top && *word == kStackPaint) ++word;
  return static_cast<std::size_t>(__stack_top - word) * sizeof(std::uint32_t);
}
std::size_t stack_size_bytes() { return static_cast<std::size_t>(__stack_top - __stack_bottom) * sizeof(std::uint32_t); }
}  // namespace vimu::boards::mps2_an386

extern "C" void vimu_reset_handler() {
  for (std::uint32_t *from = __data_load, *to = __data_start; to < __data_end;) *to++ = *from++;
  for (std::uint32_t* to = __bss_start; to < __bss_end;) *to++ = 0;
  // Paint up to a little below this function's own frame.
  std::uint32_t* const limit = static_cast<std::uint32_t*>(__builtin_frame_address(0)) - 16;
  for (std::uint32_t* word = __stack_bottom; word < limit; ++word) *word = vimu::boards::mps2_an386::kStackPaint;
  for (void (**constructor)() = __init_array_start; constructor < __init_array_end; ++constructor) (*constructor)();
  vimu::boards::mps2_an386::semihosting_exit(static_cast<std::uint32_t>(vimu_board_main()));
}

extern "C" void vimu_hard_fault_handler() {
  const vimu::boards::mps2_an386::Uart report(vimu::boards::mps2_an386::kUart1Base);
  report.enable();
  report.write("vimu-mcu: hard fault\n");
  vimu::boards::mps2_an386::semihosting_exit(4);
}

extern "C" void vimu_default_handler() {
  for (;;) {
  }
}

namespace {
using Handler = void (*)();
constexpr std::size_t kVectors = 16;  // the core's exceptions; the image enables no device interrupt
}  // namespace

// Entry 0 is the initial stack pointer, the others handlers (ARMv7-M B1.5.3).
__attribute__((section(".vectors"), used)) const Handler kVectorTable[kVectors] = {
    reinterpret_cast<Handler>(__stack_top),  // initial SP
    vimu_reset_handler,
    vimu_default_handler,     // NMI
    vimu_hard_fault_handler,  // HardFault
    vimu_hard_fault_handler,  // MemManage
    vimu_hard_fault_handler,  // BusFault
    vimu_hard_fault_handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    vimu_default_handler,  // SVCall
    vimu_default_handler,  // DebugMonitor
    nullptr,
    vimu_default_handler,  // PendSV
    vimu_systick_handler,  // SysTick
};
