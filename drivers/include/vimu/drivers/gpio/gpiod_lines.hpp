#pragma once
// libgpiod backend for the sync lines: 1.6 (Debian 12) or 2.x, chosen at compile time
// (VIMU_LIBGPIOD_V2 from pkg-config's version). Errors throw std::runtime_error naming the
// chip, the line offset and the reason (no gpiochip, line busy, no such offset).
#include <memory>
#include <string>

#include "vimu/drivers/gpio/gpio_line.hpp"

namespace vimu::drivers::gpio {

// The libgpiod API the build uses: "1.x" or "2.x".
const char* libgpiod_api();

class GpiodChip {
 public:
  // A chip name ("gpiochip0"), a path ("/dev/gpiochip0") or a label (1.x lookup).
  explicit GpiodChip(const std::string& chip);
  ~GpiodChip();
  GpiodChip(const GpiodChip&) = delete;
  GpiodChip& operator=(const GpiodChip&) = delete;

  std::unique_ptr<OutputLine> request_output(unsigned offset, const std::string& consumer);
  std::unique_ptr<InputLine> request_rising_edges(unsigned offset, const std::string& consumer);
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  void* chip_ = nullptr;  // struct gpiod_chip*
};

}  // namespace vimu::drivers::gpio
