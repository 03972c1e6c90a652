#pragma once
// Polled transmit (and a polled receive) on a CMSDK UART: the IMU stream is short packets at the
// sample rate, so a busy wait on "TX full" is all the driver needs (no interrupts, no buffer).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "registers.hpp"
#include "vimu/firmware/math/divide.hpp"

namespace vimu::boards::mps2_an386 {

class Uart {
 public:
  explicit Uart(std::uintptr_t base) : base_(base) {}
  void enable() const {
    uart(base_).baud_divider = kUartMinimumBaudDivider;
    uart(base_).control = kUartControlTxEnable | kUartControlRxEnable;
  }
  // Returns once the last byte written has left the UART's one-byte buffer for the link: a run
  // that ends while "TX full" is set loses that byte.
  void flush() const {
    while ((uart(base_).state & kUartStateTxFull) != 0U) {
    }
  }
  // True (and the byte taken) when a byte has arrived; never waits.
  bool take_received() const {
    if ((uart(base_).state & kUartStateRxFull) == 0U) return false;
    static_cast<void>(uart(base_).data);
    return true;
  }
  void write(const std::uint8_t* bytes, std::size_t size) const {
    for (std::size_t i = 0; i < size; ++i) {
      while ((uart(base_).state & kUartStateTxFull) != 0U) {
      }
      uart(base_).data = bytes[i];
    }
  }
  void write(std::string_view text) const { write(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()); }
  // A NUL-terminated message, sent as it is scanned (no strlen: 220 B of flash).
  void write(const char* text) const {
    for (; *text != '\0'; ++text) write(reinterpret_cast<const std::uint8_t*>(text), 1);
  }
  void write_decimal(std::uint64_t value) const {
    char digits[20];
    std::size_t n = 0;
    do {
      const std::uint64_t tenth = vimu::firmware::divide_by<10>(value);  // no 64-bit divide call
      digits[n++] = static_cast<char>('0' + (value - 10U * tenth));
      value = tenth;
    } while (value != 0U);
    while (n > 0) write(std::string_view(&digits[--n], 1));
  }

 private:
  std::uintptr_t base_;
};

}  // namespace vimu::boards::mps2_an386
