#include "vimu/drivers/link_spec.hpp"

#include <charconv>
#include <stdexcept>

namespace vimu::drivers {

const char* link_kind_name(LinkKind kind) {
  switch (kind) {
    case LinkKind::Can:
      return "can";
    case LinkKind::CanFd:
      return "canfd";
    case LinkKind::Serial:
      return "serial";
    case LinkKind::Pty:
      return "pty";
    case LinkKind::Candump:
      return "candump";
    case LinkKind::CandumpFd:
      return "candump-fd";
  }
  return "?";
}

LinkSpec parse_link(std::string_view text) {
  LinkSpec spec;
  const std::size_t colon = text.find(':');
  const std::string kind(text.substr(0, colon));
  const std::string target = colon == std::string_view::npos ? "" : std::string(text.substr(colon + 1));
  const std::string quoted = "link '" + std::string(text) + "'";
  auto need_target = [&](const char* what) {
    if (target.empty()) throw std::invalid_argument(quoted + ": give " + what + " after '" + kind + ":'");
  };
  if (kind == "pty") {
    if (colon != std::string_view::npos && target.empty()) {
      throw std::invalid_argument(quoted + ": give a path for the pty's name after 'pty:' (or just 'pty')");
    }
    spec.kind = LinkKind::Pty;
    spec.target = target;  // empty: only the printed /dev/pts path
  } else if (kind == "can" || kind == "canfd") {
    need_target("an interface (e.g. vcan0)");
    spec.kind = kind == "can" ? LinkKind::Can : LinkKind::CanFd;
    spec.target = target;
  } else if (kind == "candump" || kind == "candump-fd") {
    need_target("a file (- for stdout or stdin)");
    spec.kind = kind == "candump" ? LinkKind::Candump : LinkKind::CandumpFd;
    spec.target = target;
  } else if (kind == "serial") {
    need_target("a device (e.g. /dev/ttyUSB0@921600, or a pty's path)");
    spec.kind = LinkKind::Serial;
    const std::size_t at = target.rfind('@');
    spec.target = target.substr(0, at);
    if (spec.target.empty()) throw std::invalid_argument(quoted + ": give a device before '@'");
    if (at != std::string::npos) {
      const std::string baud = target.substr(at + 1);
      const auto [end, error] = std::from_chars(baud.data(), baud.data() + baud.size(), spec.baud);
      if (error != std::errc() || end != baud.data() + baud.size() || spec.baud == 0) {
        throw std::invalid_argument(quoted + ": baud '" + baud + "' is not a positive number");
      }
    }
  } else {
    throw std::invalid_argument("unknown " + quoted + " (" + kLinkGrammar + ")");
  }
  return spec;
}

}  // namespace vimu::drivers
