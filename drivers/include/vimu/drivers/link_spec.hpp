#pragma once
// The --link grammar of `vimu emulate` and `vimu host`, in one place:
//   can:IFACE | canfd:IFACE          SocketCAN, classic or CAN FD
//   serial:DEV[@BAUD]                a tty (BAUD sets it; without, the line is left as is: a pty)
//   pty[:LINK]                       a new pseudo-terminal (emulate: it prints the slave's path;
//                                    LINK: a symbolic link naming it while the emulator runs)
//   candump:FILE | candump-fd:FILE   a candump -L log (- = stdout / stdin)
#include <cstdint>
#include <string>
#include <string_view>

namespace vimu::drivers {

enum class LinkKind : std::uint8_t { Can, CanFd, Serial, Pty, Candump, CandumpFd };

struct LinkSpec {
  LinkKind kind = LinkKind::Candump;
  std::string target;      // interface, device, file or the pty's link (empty: none)
  std::uint32_t baud = 0;  // serial; 0: leave the line as it is
};

// Throws std::invalid_argument naming the problem.
LinkSpec parse_link(std::string_view text);
const char* link_kind_name(LinkKind kind);
inline constexpr const char* kLinkGrammar = "can:IFACE, canfd:IFACE, serial:DEV[@BAUD], pty[:LINK], candump:FILE, candump-fd:FILE";

}  // namespace vimu::drivers
