#pragma once
// Alarms on a running IMU: "QUANTITY>VALUE" or "QUANTITY<VALUE" on gyro_n, gyro_k, gyro_b,
// accel_n, accel_k, accel_b (the largest axis of the node), loss_rate, drift_ppm (absolute).
// State is kept per rule and per node: one node's alarm neither raises nor clears another's.
// A quantity that is not known for a node (no fit yet, a term not identified, clock not
// valid) leaves that node's alarm as it is.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vimu/host/daemon/status.hpp"

namespace vimu::host::daemon {

struct AlarmRule {
  std::string text;      // as given
  std::string quantity;  // gyro_n, ..., loss_rate, drift_ppm
  bool above = true;
  double threshold = 0;
};
// Throws std::invalid_argument naming the problem (unknown quantity, bad number, NaN).
AlarmRule parse_alarm(const std::string& text);
const std::vector<std::string>& alarm_quantities();

// The value of a quantity for a node, NaN when it is not known.
double alarm_quantity(const NodeStatus& node, const std::string& quantity);

class AlarmSet {
 public:
  explicit AlarmSet(std::vector<AlarmRule> rules) : rules_(std::move(rules)) {}
  // Evaluates every rule on every node of `status`: fills each node's `alarms` and appends
  // the raise/clear events to status.events.
  void evaluate(HostStatus& status);
  const std::vector<AlarmRule>& rules() const { return rules_; }

 private:
  struct State {
    bool active = false;
    std::uint64_t raised = 0;
  };
  std::vector<AlarmRule> rules_;
  std::map<std::pair<std::size_t, std::uint8_t>, State> states_;  // (rule, node)
};

}  // namespace vimu::host::daemon
