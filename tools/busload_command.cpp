// vimu busload: link occupancy of one node's stream for common rates and bit rates.
#include <fmt/core.h>

#include "options/cli.hpp"
#include "commands.hpp"
#include "vimu/protocol/bus_load.hpp"

namespace vimu::tools {

Command add_busload_command(cli::App& app) {
  auto rates = std::make_shared<std::vector<std::uint32_t>>(std::vector<std::uint32_t>{100, 200, 400, 1000});
  cli::App* command =
      app.add_subcommand("busload", "Print the bus/link load of one vimu node for classic CAN, CAN FD and serial (the README table)");
  add_number_option(*command, "--rates", *rates, "sample rates in Hz", {1U, 100000U})->capture_default_str();
  return {command, [rates]() {
            using namespace protocol::bus_load;
            auto percent = [](std::uint64_t ppm) { return fmt::format("{:.1f}", static_cast<double>(ppm) / 1e4); };
            fmt::print("Classic CAN, 3 frames per sample + 3 INFO frames per second; nominal / worst-case stuffing, % of bus\n");
            fmt::print("| rate Hz | 125 kbit/s | 250 kbit/s | 500 kbit/s | 1 Mbit/s |\n|---|---|---|---|---|\n");
            for (std::uint32_t rate : *rates) {
              fmt::print("| {} |", rate);
              for (std::uint32_t bit_rate : {125000U, 250000U, 500000U, 1000000U}) {
                fmt::print(" {} / {} |", percent(classic_load_ppm(rate, bit_rate, Stuffing::None)),
                           percent(classic_load_ppm(rate, bit_rate, Stuffing::WorstCase)));
              }
              fmt::print("\n");
            }
            fmt::print("\nCAN FD, one 48-byte frame per sample + one 24-byte INFO per second; nominal / worst case, % of bus\n");
            fmt::print("| rate Hz | 500k/2M | 500k/5M | 1M/8M |\n|---|---|---|---|\n");
            for (std::uint32_t rate : *rates) {
              fmt::print("| {} |", rate);
              for (auto [nominal, data] : {std::pair{500000U, 2000000U}, std::pair{500000U, 5000000U}, std::pair{1000000U, 8000000U}}) {
                fmt::print(" {} / {} |", percent(fd_load_ppm(rate, nominal, data, Stuffing::None)),
                           percent(fd_load_ppm(rate, nominal, data, Stuffing::WorstCase)));
              }
              fmt::print("\n");
            }
            fmt::print("\nSerial 8N1, {} bytes per sample packet (COBS + delimiter); % of line\n",
                       serial_packet_bytes(protocol::fd::kSampleLength));
            fmt::print("| rate Hz | 115200 | 460800 | 921600 | 3000000 |\n|---|---|---|---|---|\n");
            for (std::uint32_t rate : *rates) {
              fmt::print("| {} |", rate);
              for (std::uint32_t baud : {115200U, 460800U, 921600U, 3000000U}) {
                fmt::print(" {} |", percent(serial_load_ppm(rate, baud)));
              }
              fmt::print("\n");
            }
            return kExitOk;
          }};
}

}  // namespace vimu::tools
