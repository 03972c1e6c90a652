#include "vimu/host/daemon/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace vimu::host::daemon {

void LatencyHistogram::add(std::int64_t duration_ns) {
  const std::int64_t d = std::max<std::int64_t>(0, duration_ns);
  std::size_t bin = kBins - 1;
  if (d < kFineLimitNs) {
    bin = static_cast<std::size_t>(d / kFineBinNs);
  } else if (d < kCoarseLimitNs) {
    bin = static_cast<std::size_t>(kFineLimitNs / kFineBinNs + (d - kFineLimitNs) / kCoarseBinNs);
  }
  ++bins_[bin];
  ++count_;
  max_ns_ = std::max(max_ns_, d);
}

std::int64_t LatencyHistogram::quantile_ns(double q) const {
  if (count_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t bin = 0; bin < kBins; ++bin) {
    seen += bins_[bin];
    if (seen >= std::max<std::uint64_t>(rank, 1)) {
      constexpr auto fine_bins = static_cast<std::size_t>(kFineLimitNs / kFineBinNs);
      if (bin < fine_bins) return static_cast<std::int64_t>(bin + 1) * kFineBinNs;
      if (bin < kBins - 1) return kFineLimitNs + static_cast<std::int64_t>(bin - fine_bins + 1) * kCoarseBinNs;
      return max_ns_;
    }
  }
  return max_ns_;
}

}  // namespace vimu::host::daemon
