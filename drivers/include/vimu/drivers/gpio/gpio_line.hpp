#pragma once
// GPIO lines as the emulator's sync signals see them: an output (data-ready, camera
// trigger) and an edge input (sync-in). The libgpiod backend (gpiod_lines.hpp) and test
// fakes implement these; the timing logic (sync_signals.hpp) only sees the interfaces.
#include <cstddef>
#include <cstdint>

namespace vimu::drivers::gpio {

struct EdgeEvent {
  std::int64_t timestamp_ns = 0;  // CLOCK_MONOTONIC (the kernel's default for line events)
  bool rising = true;
};

class OutputLine {
 public:
  virtual ~OutputLine() = default;
  virtual void set(bool active) = 0;
};

class InputLine {
 public:
  virtual ~InputLine() = default;
  // Edges that are pending now, without waiting; returns how many were written to `out`.
  virtual std::size_t read_pending(EdgeEvent* out, std::size_t capacity) = 0;
};

}  // namespace vimu::drivers::gpio
