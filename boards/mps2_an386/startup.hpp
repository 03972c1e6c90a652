#pragma once
// What startup.cpp gives the rest of the image: the entry the reset handler calls, the SysTick
// handler it installs, and the painted stack's measurements.
#include <cstddef>

extern "C" {
int vimu_board_main();        // main.cpp (C++ forbids calling main itself)
void vimu_systick_handler();  // main.cpp
}

namespace vimu::boards::mps2_an386 {
// Bytes of stack ever used (the painted words still intact are at the bottom), and the region.
std::size_t stack_high_water_bytes();
std::size_t stack_size_bytes();
}  // namespace vimu::boards::mps2_an386
