#pragma once
// A fixed-memory histogram of non-negative durations for quantiles: 1 us bins to 20 ms,
// then 1 ms bins to 2 s, and one overflow bin; the maximum kept exactly.
#include <array>
#include <cstdint>

namespace vimu::host::daemon {

class LatencyHistogram {
 public:
  static constexpr std::int64_t kFineBinNs = 1'000, kFineLimitNs = 20'000'000;
  static constexpr std::int64_t kCoarseBinNs = 1'000'000, kCoarseLimitNs = 2'000'000'000;
  static constexpr std::size_t kBins =
      static_cast<std::size_t>(kFineLimitNs / kFineBinNs + (kCoarseLimitNs - kFineLimitNs) / kCoarseBinNs + 1);
  void add(std::int64_t duration_ns);
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  // Upper edge of the bin that holds the q-quantile (the maximum if in the overflow bin).
  std::int64_t quantile_ns(double q) const;

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};
static_assert(LatencyHistogram::kBins == 20000 + 1980 + 1);

}  // namespace vimu::host::daemon
