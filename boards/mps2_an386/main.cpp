// The vimu firmware core on an MPS2 AN386 (Cortex-M4): the settings text from the
// provisioning sector, one sample per SysTick period (paced=1) or as fast as the UART takes,
// each sample's serial bytes on UART0. Every sample is timed with SysTick; at the end UART1
// gets one report line (samples, ticks per sample, stack used) and semihosting ends the run.
// A paced run holds its link open after the report until a byte arrives on UART0 (at most
// kLingerSeconds): a pty that closes discards what its reader has not read yet, so the runner
// sends that byte once the reader has taken the whole stream.
// Under qemu -icount shift=0 one SysTick tick is 40 instructions (../shared/notes/mcu-qemu.md).
#include <cstddef>
#include <cstdint>
#include <new>
#include <string_view>

#include "registers.hpp"
#include "startup.hpp"
#include "uart.hpp"
#include "vimu/boards/board_settings.hpp"
#include "vimu/firmware/imu_emulator.hpp"

extern "C" {
extern const char __settings_start[];
extern const char __settings_size[];  // a linker symbol: its address is the size
}

namespace {

using namespace vimu::boards::mps2_an386;

volatile std::uint32_t g_ticks = 0;  // SysTick periods since start (paced runs), modulo 2^32
constexpr std::uint32_t kLingerSeconds = 10;

// The emulator is built at run time in zeroed RAM: as a constant-initialized global its
// 4.8 KB image (default member values) would also be copied into flash as .data.
alignas(vimu::firmware::ImuEmulator) std::byte g_imu_storage[sizeof(vimu::firmware::ImuEmulator)];
// The configuration (1.9 KB: the error tables) is needed only until configure() returns and the
// step output only after: they share RAM instead of the configuration taking stack.
union Scratch {
  Scratch() {}
  vimu::firmware::ImuConfig config;
  vimu::firmware::StepOutput out;
};
Scratch g_scratch;

// False (with the reason on `text`) when the settings do not make a configuration.
[[gnu::noinline]] bool configure(vimu::firmware::ImuEmulator& imu, const vimu::boards::BoardSettings& settings, std::uint16_t& rate_hz,
                                 const Uart& text) {
  const vimu::firmware::ImuConfig& config = *new (&g_scratch.config) vimu::firmware::ImuConfig(vimu::boards::imu_config(settings));
  rate_hz = config.rate_hz;
  const bool ok = imu.configure(config) == vimu::firmware::ConfigError::None;
  if (!ok) {
    text.write("vimu-mcu: bad configuration: ");
    text.write(imu.error_detail());
    text.write("\n");
  }
  new (&g_scratch.out) vimu::firmware::StepOutput();
  return ok;
}

// Ticks from `earlier` to `later` on the down counter (one wrap at most).
std::uint32_t elapsed(std::uint32_t earlier, std::uint32_t later, std::uint32_t reload) {
  return earlier >= later ? earlier - later : earlier + (reload + 1U) - later;
}

struct Timing {
  std::uint64_t step_ticks = 0, uart_ticks = 0;
  std::uint32_t step_max = 0;
};

[[gnu::noinline]] void report(const Uart& out, const vimu::boards::BoardSettings& settings, std::uint64_t samples, const Timing& timing) {
  out.write("vimu-mcu: samples=");
  out.write_decimal(samples);
  out.write(" step_ticks=");
  out.write_decimal(timing.step_ticks);
  out.write(" step_ticks_max=");
  out.write_decimal(timing.step_max);
  out.write(" uart_ticks=");
  out.write_decimal(timing.uart_ticks);
  out.write(" tick_hz=");
  out.write_decimal(kProcessorClockHz);
  out.write(" stack_bytes=");
  out.write_decimal(stack_high_water_bytes());
  out.write(" stack_size=");
  out.write_decimal(stack_size_bytes());
  out.write(" paced=");
  out.write_decimal(settings.paced ? 1U : 0U);
  out.write("\n");
}

}  // namespace

extern "C" void vimu_systick_handler() { g_ticks = g_ticks + 1U; }

namespace {
// Waits (SysTick still running at the sample rate) for one byte on `link`, at most kLingerSeconds.
void linger(const Uart& link, std::uint16_t rate_hz) {
  const std::uint32_t start = g_ticks;
  while (!link.take_received() && g_ticks - start < kLingerSeconds * rate_hz) asm volatile("wfi");
}
}  // namespace

extern "C" int vimu_board_main() {
  const Uart stream(kUart0Base), text(kUart1Base);
  stream.enable();
  text.enable();
  vimu::boards::BoardSettings settings;
  const std::string_view sector(__settings_start, reinterpret_cast<std::size_t>(__settings_size));
  const vimu::boards::SettingsResult parsed = vimu::boards::parse_board_settings(sector, settings);
  if (parsed.error != vimu::boards::SettingsError::None) {
    text.write("vimu-mcu: settings '");
    text.write(parsed.item);
    text.write("': ");
    text.write(vimu::boards::describe(parsed.error));
    text.write("\n");
    return 2;
  }
  vimu::firmware::ImuEmulator& imu = *new (g_imu_storage) vimu::firmware::ImuEmulator();
  std::uint16_t rate_hz = 1;
  if (!configure(imu, settings, rate_hz, text)) return 3;
  vimu::firmware::StepOutput& out = g_scratch.out;
  const std::uint32_t reload = settings.paced ? kProcessorClockHz / rate_hz - 1U : kSysTickMaxReload;
  systick().reload = reload;
  systick().current = 0;
  systick().control = kSysTickEnable | kSysTickProcessorClock | (settings.paced ? kSysTickInterrupt : 0U);

  Timing timing;
  std::uint64_t k = 0;
  for (; settings.count == 0 || k < settings.count; ++k) {
    if (settings.paced) {
      // Sample k waits for tick k + 1 (wrap-safe: a 32-bit word is read in one access).
      while (static_cast<std::int32_t>(g_ticks - static_cast<std::uint32_t>(k)) <= 0) asm volatile("wfi");
    }
    const std::uint32_t before = systick().current;
    if (imu.step(out) != vimu::firmware::StepResult::Ok) break;
    const std::uint32_t stepped = systick().current;
    stream.write(out.serial_bytes.data(), out.serial_size);
    const std::uint32_t sent = systick().current;
    const std::uint32_t step_ticks = elapsed(before, stepped, reload);
    timing.step_ticks += step_ticks;
    timing.step_max = step_ticks > timing.step_max ? step_ticks : timing.step_max;
    timing.uart_ticks += elapsed(stepped, sent, reload);
  }
  stream.flush();
  report(text, settings, k, timing);
  if (settings.paced) linger(stream, rate_hz);
  return 0;
}
