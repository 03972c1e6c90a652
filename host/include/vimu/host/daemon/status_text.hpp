#pragma once
// Two renderings of a HostStatus that need only the standard library: the Prometheus text
// exposition (HELP and TYPE for every family, families grouped, base units in names,
// counters ending in _total, node / axis / reason labels; noise terms only when identified)
// and the lines of the live view (every node, one block each).
#include <string>
#include <vector>

#include "vimu/host/daemon/status.hpp"

namespace vimu::host::daemon {

std::string prometheus_text(const HostStatus& status);
std::vector<std::string> live_view_lines(const HostStatus& status);

}  // namespace vimu::host::daemon
