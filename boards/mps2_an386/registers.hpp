#pragma once
// Registers of the ARM MPS2 AN386 board (Cortex-M4) that the image uses: two CMSDK APB UARTs
// and the core's SysTick. Addresses from the AN386 application note / qemu's mps2 machine.
#include <cstdint>

namespace vimu::boards::mps2_an386 {

// CMSDK APB UART (ARM DDI 0479): UART0 carries the IMU's serial stream, UART1 the board's
// text reports (settings errors, measurements).
inline constexpr std::uintptr_t kUart0Base = 0x40004000U;
inline constexpr std::uintptr_t kUart1Base = 0x40005000U;
struct CmsdkUart {
  volatile std::uint32_t data;          // 0x00: write a byte to send, read the byte received
  volatile std::uint32_t state;         // 0x04: bit 0 TX buffer full, bit 1 RX buffer full
  volatile std::uint32_t control;       // 0x08: bit 0 TX enable, bit 1 RX enable
  volatile std::uint32_t interrupt;     // 0x0C
  volatile std::uint32_t baud_divider;  // 0x10: >= 16
};
inline constexpr std::uint32_t kUartStateTxFull = 1U << 0;
inline constexpr std::uint32_t kUartStateRxFull = 1U << 1;
inline constexpr std::uint32_t kUartControlTxEnable = 1U << 0;
inline constexpr std::uint32_t kUartControlRxEnable = 1U << 1;
inline constexpr std::uint32_t kUartMinimumBaudDivider = 16U;
static_assert(sizeof(CmsdkUart) == 0x14, "CMSDK UART register layout");

// SysTick (ARMv7-M): a 24-bit down counter on the processor clock, 25 MHz on this board.
inline constexpr std::uintptr_t kSysTickBase = 0xE000E010U;
struct SysTick {
  volatile std::uint32_t control;  // CSR: bit 0 enable, bit 1 interrupt, bit 2 processor clock
  volatile std::uint32_t reload;   // RVR: 24 bits
  volatile std::uint32_t current;  // CVR: write clears
  volatile std::uint32_t calibration;
};
inline constexpr std::uint32_t kSysTickEnable = 1U << 0;
inline constexpr std::uint32_t kSysTickInterrupt = 1U << 1;
inline constexpr std::uint32_t kSysTickProcessorClock = 1U << 2;
inline constexpr std::uint32_t kSysTickMaxReload = 0x00FFFFFFU;
inline constexpr std::uint32_t kProcessorClockHz = 25000000U;
static_assert(sizeof(SysTick) == 0x10, "SysTick register layout");

inline CmsdkUart& uart(std::uintptr_t base) { return *reinterpret_cast<CmsdkUart*>(base); }
inline SysTick& systick() { return *reinterpret_cast<SysTick*>(kSysTickBase); }

}  // namespace vimu::boards::mps2_an386
