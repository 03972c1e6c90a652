#include "vimu/host/daemon/alarms.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace vimu::host::daemon {

const std::vector<std::string>& alarm_quantities() {
  static const std::vector<std::string> kQuantities = {"gyro_n",  "gyro_k",  "gyro_b",    "accel_n",
                                                       "accel_k", "accel_b", "loss_rate", "drift_ppm"};
  return kQuantities;
}

AlarmRule parse_alarm(const std::string& text) {
  const std::size_t at = text.find_first_of("<>");
  if (at == std::string::npos || at == 0) throw std::invalid_argument("alarm '" + text + "': use QUANTITY>VALUE or QUANTITY<VALUE");
  AlarmRule rule;
  rule.text = text;
  rule.quantity = text.substr(0, at);
  rule.above = text[at] == '>';
  const auto& known = alarm_quantities();
  if (std::find(known.begin(), known.end(), rule.quantity) == known.end()) {
    std::string list;
    for (const auto& q : known) list += (list.empty() ? "" : ", ") + q;
    throw std::invalid_argument("alarm '" + text + "': unknown quantity '" + rule.quantity + "' (" + list + ")");
  }
  const std::string number = text.substr(at + 1);
  const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), rule.threshold);
  if (number.empty() || error != std::errc() || end != number.data() + number.size() || !std::isfinite(rule.threshold)) {
    throw std::invalid_argument("alarm '" + text + "': '" + number + "' is not a finite number");
  }
  return rule;
}

double alarm_quantity(const NodeStatus& node, const std::string& quantity) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (quantity == "loss_rate") {
    const double lost = static_cast<double>(node.lost + node.incomplete);
    const double total = lost + static_cast<double>(node.samples);
    return total > 0 ? lost / total : nan;
  }
  if (quantity == "drift_ppm") return node.clock_valid ? std::fabs(node.drift_ppm) : nan;
  if (!node.noise_fitted) return nan;
  const bool gyro = quantity.rfind("gyro_", 0) == 0;
  const char term = quantity.back();
  double largest = nan;
  for (std::size_t c = 0; c < kChannels; ++c) {
    if (channel_is_gyro(c) != gyro) continue;
    const ChannelNoise& n = node.noise[c];
    const TermStatus& t = term == 'n' ? n.white : term == 'k' ? n.random_walk : n.bias_instability;
    if (!t.identified) continue;
    largest = std::isnan(largest) ? t.estimate : std::max(largest, t.estimate);
  }
  return largest;
}

void AlarmSet::evaluate(HostStatus& status) {
  for (NodeStatus& node : status.nodes) {
    node.alarms.clear();
    for (std::size_t r = 0; r < rules_.size(); ++r) {
      const AlarmRule& rule = rules_[r];
      State& state = states_[{r, node.node}];
      const double value = alarm_quantity(node, rule.quantity);
      if (!std::isnan(value)) {
        const bool now_active = rule.above ? value > rule.threshold : value < rule.threshold;
        if (now_active != state.active) {
          state.active = now_active;
          if (now_active) ++state.raised;
          status.events.push_back({status.time_ns, node.node, now_active, rule.text, value, rule.threshold});
        }
      }
      node.alarms.push_back({rule.text, state.active, state.raised, value});
    }
  }
}

}  // namespace vimu::host::daemon
